"""SpCoMapGAN inference (docs/method.md#spcomapgan) and its MRF refinement.

- :class:`SpCoMapGAN`: the paper's inference loop: concepts give the generator its
  condition ``C_tmp``; the completed map ``C`` gives the concepts their cells.
- :class:`SpCoMapGANMRF` **[beyond the paper]**: the SpCoMapGAN map refined by a few
  Potts-MRF Gibbs sweeps so that regions end at walls.

Both label the generator's classes (``labels_``; ``cell_posterior`` over those classes). The
generator is anything of the :class:`~spcomapgan.concepts.base.Generator` protocol: a condition
batch ``(N, L+3, G, G)`` float32 in, class probabilities ``(N, L, G, G)`` out. The trained U-Net
comes in two such forms: :class:`~spcomapgan.completion.numpy_unet.NumpyUNet` (its forward pass
in numpy, so ``map-session`` never imports torch) and
:class:`~spcomapgan.completion.networks.ArrayGenerator` (the torch module, in eval mode without
gradients); this module imports no torch.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.special import logsumexp

from spcomapgan.completion.conditions import encode_condition, encode_soft_condition
from spcomapgan.concepts.alignment import align_concepts, concept_place_names
from spcomapgan.concepts.anchoring import LocalEvidence, class_word_evidence, region_place_names, word_anchored_seeds
from spcomapgan.concepts.base import MAX_LABELS, ConceptSampler, Generator, HomeData, check_init, \
    concept_log_likelihood, entropy, log_dirichlet, sample_parameters, sample_rows, set_modality_weights, word_means
from spcomapgan.concepts.arrangement import ArrangementPrior
from spcomapgan.concepts.naming import GATE_METRICS, NAME_METRICS, NAME_POOLINGS, cell_name_posterior, gate_radii, \
    shared_class_indices
from spcomapgan.concepts.potts import PottsSampler
from spcomapgan.concepts.simple import SimpleConceptModel
from spcomapgan.core.checks import as_rng, check_random_state, float_param, int_param, single_thread_blas
from spcomapgan.core.grid import FREE, NO_LABEL
from spcomapgan.core.vocabulary import normalise_place_words

__all__ = ["CONDITIONS", "SpCoMapGAN", "SpCoMapGANMRF"]

CONDITIONS = ("concepts", "words")
"""How ``C_tmp`` is made: the paper's argmax concept per observed cell, or word-anchored."""

NAMINGS = ("concept", "region", "cell")
"""How the map's cells get their place names (the ``naming`` argument)."""


def _choice(name: str, value, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ValueError(f"{name}: expected one of {', '.join(allowed)}, got {value!r}")
    return value


def _generator_classes(generator) -> int | None:
    n = getattr(generator, "n_classes", None)
    return int(n) if isinstance(n, (int, np.integer)) else None


class SpCoMapGAN(ConceptSampler):
    """SpCoMapGAN inference (docs/method.md#spcomapgan).

    0. **burn-in**: :class:`SimpleConceptModel` for ``burn_in`` sweeps on the observed
       cells; concepts are aligned to classes (:func:`align_concepts` on each concept's
       word counts, ``align_min_count``).
    Each of ``n_cycles`` cycles:

    1. pseudo ``pi``: uniform in the first cycle, afterwards
       ``pi ~ Dir(alpha + n)``, ``n_l`` = free cells of the previous ``C`` whose class
       maps to concept ``l``;
    2. ``C_tmp`` (Eq. 15): every observed cell takes the argmax concept of its
       posterior ``log pi_l + F_i . log theta_l + S_i . log w_l``, mapped to its class;
       concepts without a class give no label; encoded with
       :func:`~spcomapgan.completion.conditions.encode_condition` (``soft_condition=True``: the
       seeds carry the class-aggregated posterior instead, via ``encode_soft_condition``);
    3. ``C`` (Eqs. 16-17): the generator's class distribution, argmax on free cells;
    4. ``theta_l, w_l`` are drawn given ``C``: every observed free cell belongs to the
       concept of its class in ``C`` (``concept_of_class_``; observed non-free cells keep
       their ``C_tmp`` concept);
    5. re-alignment: Hungarian on the new word counts; classes left unmatched keep their
       previous concept when it is free, else take the lowest free concept, so that
       every class (while concepts last) has a concept to train in step 4.

    Args:
        generator: a :class:`~spcomapgan.concepts.base.Generator`: a callable mapping a condition
            batch, an ``(N, L+3, G, G)`` float32 numpy array, to ``(N, L, G, G)`` class
            probabilities (e.g. :class:`~spcomapgan.completion.numpy_unet.NumpyUNet`, or a torch
            module wrapped in :class:`~spcomapgan.completion.networks.ArrayGenerator`); its
            ``n_classes`` and ``grid_size`` attributes, when it has them, are checked.
        class_place_words: per generator class its place-name word(s): a list (class
            order) or a dict ``{class name: words}`` (then ordered by ``class_names``
            when given); ``None``: the tokens of ``class_names`` (:func:`default_place_words`).
        class_names: the generator's class names (checkpoint ``meta["class_names"]``).
        n_concepts: concepts of the simple model (``None``: the number of classes).
        alpha, chi, beta: Dirichlet concentrations (``pi``, ``theta``, ``w``).
        burn_in: simple-model sweeps before the first cycle.
        n_cycles: generator cycles (>= 1).
        align_min_count: a concept aligns to a class only with more than this many
            heard words of the class's name (0.5: at least one).
        soft_condition: seeds carry a class distribution instead of a one-hot label.
        output: ``"final"`` (``labels_`` = the last cycle's ``C``, as in the paper) or
            ``"mean"`` (argmax of ``class_probs_``).
        name_fallback: for :meth:`predicted_place_names`, a class whose concept heard no
            place name is named by its own first place word (else ``""``).
        init: the simple model's initialisation (``"kmeans++"`` or ``"random"``).
        condition: ``"concepts"`` (step 2 as above, the paper) or ``"words"``
            (word-anchored, docs/method.md#word-anchored-conditions: an observed cell's seed
            is the class of the place names heard there, weighted by their counts, plus
            ``image_weight`` x the class posterior of its image features; cells with
            neither get no seed and are left to the generator).
        image_weight: the image evidence's weight in a word-anchored ``C_tmp`` (>= 0).
        word_weight, feature_weight: multiply the word and image-feature counts in the
            concept model's likelihood (modality weights, > 0; 1: counts as given).
        completion: ``"argmax"`` (``C`` is the generator's argmax, the paper) or
            ``"sample"`` (``C`` is drawn per cell from the class probabilities and
            ``C_tmp``'s concepts or classes from their posterior, each cycle: a Gibbs
            sampler whose cycle-averaged ``class_probs_`` estimate the posterior;
            docs/method.md#sampled-posterior).
        local_rho, local_scale: the local evidence of heard place names
            (:class:`~spcomapgan.concepts.anchoring.LocalEvidence`; ``local_rho = 0``: none):
            every cycle's class probabilities are multiplied by it before ``C`` is taken.
        naming: ``"concept"`` (a class is named by its concept's most heard place word),
            ``"region"`` (by the most heard of its own place words in the cells the final
            map gives it; docs/method.md#place-names) or ``"cell"`` (every cell by its own
            posterior over the place names: the map's class prior times the local evidence of
            the names heard nearby, :func:`~spcomapgan.concepts.naming.cell_name_posterior`,
            docs/method.md#cell-naming).
        name_rho, name_scale, name_prior, name_prior_reach: ``naming="cell"``'s local evidence of a heard
            name (it names a cell ``d`` steps away with probability ``name_rho * exp(-d / name_scale)``),
            the power of the map's prior over the names (1: as it is, 0: the local evidence alone) and
            the distance (cells; 0: none) over which that power grows from 0 at a hearing.
        name_metric, name_pooling: ``naming="cell"``'s distance (``"geodesic"`` through free cells
            or ``"euclidean"``) and how a name's hearings combine (``"sum"``: all; ``"max"``: the nearest).
        name_gate, name_gate_metric: ``naming="cell"``'s gate (cells; 0: none): a cell within it of its
            nearest hearing of a place name takes that hearing's names (docs/method.md#cell-naming);
            its distance ``"euclidean"`` (between cell centres; the map's answers at positions are
            then gated from the position itself) or ``"geodesic"`` (4-connected, through free cells).
        name_share, name_exclusion, name_shared_classes: ``naming="cell"``'s factors for the rooms
            nobody named: the power of the home's class shares in the names' prior (0: none), the
            factor of a name heard in the home (1: none) and the classes exempt from it, whose rooms
            share one name (``["bedroom"]``; :func:`~spcomapgan.concepts.naming.home_name_factor`).
        name_arrangement, name_arrangement_weight: ``naming="cell"``'s arrangement prior, bins in cells
            (:class:`~spcomapgan.concepts.arrangement.ArrangementPrior` or ``None``), and its weight.
        name_gate_same: with an arrangement prior, each name's gate is at most how far its teaching
            names the space around it there (0: ``name_gate`` for all; ``naming.gate_radii``).
        alignment: ``"one_to_one"`` (Hungarian) or ``"best"`` (each concept to its best
            class; several concepts may share a class).

    Fitted: ``labels_`` ``(G, G)`` int8 (class per free cell, ``-1`` elsewhere), ``class_probs_``
    ``(L, G, G)`` float32 (mean over cycles; 0 on non-free cells), ``entropy_`` ``(G, G)`` (nats; 0
    on non-free cells), ``condition_`` (the last ``C_tmp``), ``cycle_labels_`` ``(n_cycles, G, G)``,
    ``theta_``, ``w_`` (+ ``log_*``), ``feature_counts_``, ``word_counts_``, ``concept_of_class_``
    ``(L,)``, ``class_of_concept_`` ``(n_concepts,)``, ``members_`` ``(n_concepts, L)`` bool (the
    concepts serving each class), ``place_word_of_class_`` (list of ``L`` words), ``local_evidence_``
    (the :class:`~spcomapgan.concepts.anchoring.LocalEvidence` or ``None``), ``burn_in_model_``,
    ``class_names_``, ``class_place_words_``, ``vocabulary_``, ``occupancy_``; with cell naming
    ``name_columns_``, ``name_probs_`` and ``name_gates_`` (cells, per name). :meth:`cell_posterior`
    is ``class_probs_`` (the sampler interface: :mod:`spcomapgan.concepts.base`).
    """

    needs_generator = True
    has_entropy = True

    def __init__(
        self,
        generator: Generator,
        class_place_words=None,
        n_concepts: int | None = None,
        alpha: float = 1.0,
        chi: float = 1.0,
        beta: float = 0.1,
        burn_in: int = 100,
        n_cycles: int = 10,
        *,
        class_names: Sequence[str] | None = None,
        align_min_count: float = 0.5,
        soft_condition: bool = False,
        output: str = "final",
        name_fallback: bool = True,
        init: str = "kmeans++",
        condition: str = "concepts",
        image_weight: float = 0.0,
        word_weight: float = 1.0,
        feature_weight: float = 1.0,
        completion: str = "argmax",
        local_rho: float = 0.0,
        local_scale: float = 3.0,
        naming: str = "concept",
        alignment: str = "one_to_one",
        name_rho: float = 0.9,
        name_scale: float = 3.0,
        name_prior: float = 1.0,
        name_metric: str = "geodesic",
        name_pooling: str = "sum",
        name_gate: float = 0.0,
        name_share: float = 0.0,
        name_exclusion: float = 1.0,
        name_shared_classes: Sequence[str] = (),
        name_gate_metric: str = "euclidean",
        name_arrangement: ArrangementPrior | None = None,
        name_arrangement_weight: float = 0.0,
        name_gate_same: float = 0.0,
        name_prior_reach: float = 0.0,
        random_state=None,
    ) -> None:
        if not callable(generator):
            raise ValueError(f"generator: expected a callable of condition arrays (concepts.base.Generator), "
                             f"got {type(generator).__name__}")
        words, names = normalise_place_words(class_place_words, class_names)
        self.generator = generator
        self.class_place_words = class_place_words
        self.class_names = class_names
        self._words = words
        self._names = names
        L = len(words)
        gl = _generator_classes(generator)
        if gl is not None and gl != L:
            raise ValueError(
                f"the generator has {gl} classes but class_place_words gives {L}: "
                "pass one entry of place-name words per generator class, in the generator's class order"
            )
        self.n_classes = L
        self.n_concepts = L if n_concepts is None else int_param("n_concepts", n_concepts, 1, MAX_LABELS)
        self.alpha = float_param("alpha", alpha)
        self.chi = float_param("chi", chi)
        self.beta = float_param("beta", beta)
        self.burn_in = int_param("burn_in", burn_in, 0)
        self.n_cycles = int_param("n_cycles", n_cycles, 1)
        self.align_min_count = float_param("align_min_count", align_min_count, strict=False)
        if not isinstance(soft_condition, bool):
            raise ValueError(f"soft_condition: expected a bool, got {soft_condition!r}")
        self.soft_condition = soft_condition
        if output not in ("final", "mean"):
            raise ValueError(f"output: expected 'final' or 'mean', got {output!r}")
        self.output = output
        self.name_fallback = bool(name_fallback)
        self.init = check_init(init)
        self.condition = _choice("condition", condition, CONDITIONS)
        if self.condition == "words" and soft_condition:
            raise ValueError("soft_condition: only with condition='concepts' (word-anchored seeds are counts)")
        self.image_weight = float_param("image_weight", image_weight, strict=False)
        set_modality_weights(self, feature_weight, word_weight)
        self.completion = _choice("completion", completion, ("argmax", "sample"))
        self.local_rho = float_param("local_rho", local_rho, strict=False, maximum=0.999)
        self.local_scale = float_param("local_scale", local_scale)
        self.naming = _choice("naming", naming, NAMINGS)
        self.name_rho = float_param("name_rho", name_rho, strict=False, maximum=0.999)
        self.name_scale = float_param("name_scale", name_scale)
        self.name_prior = float_param("name_prior", name_prior, strict=False)
        self.name_metric = _choice("name_metric", name_metric, NAME_METRICS)
        self.name_pooling = _choice("name_pooling", name_pooling, NAME_POOLINGS)
        self.name_gate = float_param("name_gate", name_gate, strict=False)
        self.name_share = float_param("name_share", name_share, strict=False)
        self.name_exclusion = float_param("name_exclusion", name_exclusion, maximum=1.0)
        self._shared = shared_class_indices("name_shared_classes", name_shared_classes, names)
        self.name_shared_classes = list(name_shared_classes)
        self.name_gate_metric = _choice("name_gate_metric", name_gate_metric, GATE_METRICS)
        self.name_arrangement = ArrangementPrior.check("name_arrangement", name_arrangement)
        self.name_arrangement_weight = float_param("name_arrangement_weight", name_arrangement_weight, strict=False)
        self.name_gate_same = float_param("name_gate_same", name_gate_same, strict=False, maximum=1.0)
        self.name_prior_reach = float_param("name_prior_reach", name_prior_reach, strict=False)
        self.alignment = _choice("alignment", alignment, ("one_to_one", "best"))
        check_random_state(random_state)
        self.random_state = random_state

    @property
    def resolved_place_words(self) -> list[list[str]]:
        """The place-name words of each class as used (lower case, defaults filled in)."""
        return [list(w) for w in self._words]

    # ---------------------------------------------------------------- generator
    def _complete(self, occupancy: np.ndarray, cond: np.ndarray, soft: np.ndarray | None) -> np.ndarray:
        """``(L, G, G)`` float64 class distribution of the generator for one condition."""
        L = self.n_classes
        if soft is None:
            x = encode_condition(occupancy, cond, L)
        else:
            x = encode_soft_condition(occupancy, soft, cond >= 0)
        p = self.generator_probabilities(x[None])
        if p.shape != (1, L) + occupancy.shape:
            raise ValueError(
                f"generator output has shape {p.shape}, expected (1, {L}, {occupancy.shape[0]}, {occupancy.shape[1]}) "
                f"class probabilities ({L} classes from class_place_words)"
            )
        p = p[0]
        free = occupancy == FREE
        pf = p[:, free]
        if not (np.isfinite(pf).all() and (pf >= 0).all()):
            raise ValueError("generator output: class probabilities must be finite and non-negative on free cells")
        s = pf.sum(axis=0)
        pf = np.where(s > 0, pf / np.where(s > 0, s, 1.0), 1.0 / L)
        out = np.zeros_like(p)
        out[:, free] = pf
        return out

    def generator_probabilities(self, condition: np.ndarray) -> np.ndarray:
        """The generator's class probabilities ``(N, L, G, G)`` float64 for a condition batch
        ``(N, L+3, G, G)`` float32 (``self.generator`` called on the array)."""
        return np.asarray(self.generator(condition), dtype=np.float64)

    # ---------------------------------------------------------------- alignment
    def _align(self, word_counts: np.ndarray, vocabulary, previous: np.ndarray | None):
        class_of_concept, scores = align_concepts(word_counts, vocabulary, self._words, min_mass=self.align_min_count,
                                                  return_scores=True, one_to_one=self.alignment == "one_to_one")
        L = self.n_classes
        concept_of_class = np.full(L, -1, dtype=np.intp)
        matched = class_of_concept >= 0
        # the primary concept of a class: its best-scoring one (the only one when one-to-one)
        order = np.flatnonzero(matched)[np.argsort(scores[matched, class_of_concept[matched]], kind="stable")]
        concept_of_class[class_of_concept[order]] = order
        used = np.zeros(self.n_concepts, dtype=bool)
        used[matched] = True
        for k in range(L):  # unmatched classes: previous concept when free, else the lowest free
            if concept_of_class[k] >= 0:
                continue
            if previous is not None and previous[k] >= 0 and not used[previous[k]]:
                concept_of_class[k] = previous[k]
                used[previous[k]] = True
        for k in range(L):
            if concept_of_class[k] < 0:
                free = np.flatnonzero(~used)
                if free.size:
                    concept_of_class[k] = free[0]
                    used[free[0]] = True
        return class_of_concept, concept_of_class

    def _members(self, class_of_concept: np.ndarray, concept_of_class: np.ndarray) -> np.ndarray:
        """``(L_c, L)`` bool: concept ``l`` serves class ``k`` (aligned to it, or its fallback concept)."""
        m = np.zeros((self.n_concepts, self.n_classes), dtype=bool)
        ok = class_of_concept >= 0
        m[np.flatnonzero(ok), class_of_concept[ok]] = True
        ok = concept_of_class >= 0
        m[concept_of_class[ok], np.flatnonzero(ok)] = True
        return m

    def class_scores(self, ll: np.ndarray) -> np.ndarray:
        """``(M, L)`` per class the best of its concepts' columns of ``ll`` ``(M, L_c)`` (a class
        without a concept: the row's lowest score)."""
        if not ll.size:
            return np.zeros((ll.shape[0], self.n_classes))
        mem = self.members_
        best = np.where(mem[None], ll[:, :, None], -np.inf).max(axis=1)
        return np.where(mem.any(axis=0)[None], best, ll.min(axis=1, keepdims=True))

    # ---------------------------------------------------------------- fit
    def fit(self, occupancy, F, S, observed, vocabulary=None, random_state=None) -> "SpCoMapGAN":
        """Burn-in and ``n_cycles`` generator cycles on one home (``vocabulary`` required); returns ``self``."""
        data = HomeData(occupancy, F, S, observed, vocabulary, need_vocabulary=True)
        occ = data.occupancy
        if occ.shape[0] != occ.shape[1]:
            raise ValueError(f"occupancy: the generator needs a square (G, G) grid, got {occ.shape}")
        gs = getattr(self.generator, "grid_size", None)
        if isinstance(gs, (int, np.integer)) and int(gs) != occ.shape[0]:
            raise ValueError(f"the generator was built for {gs}x{gs} grids but occupancy is "
                             f"{occ.shape[0]}x{occ.shape[1]}")
        rng = as_rng(self.random_state if random_state is None else random_state)
        with single_thread_blas():
            self._run(data, rng)
            if self.naming in ("region", "cell"):
                self.place_word_of_class_ = region_place_names(self.labels_, data.cells, data.S, data.vocabulary,
                                                               self._words, self.n_classes)
            self.name_columns_, self.name_probs_, self.name_gates_ = None, None, None
            if self.naming == "cell":
                self.name_gates_ = gate_radii(self.name_gate, data.vocabulary, self._words, self.name_arrangement,
                                              self.name_gate_same)
                self.name_columns_, self.name_probs_ = cell_name_posterior(
                    self.class_probs_, self.labels_, occ == FREE, data.cells, data.S, data.vocabulary, self._words,
                    self.name_rho, self.name_scale, self.beta, self.name_prior, self.name_metric, self.name_pooling,
                    self.name_gates_, self.name_share, self.name_exclusion,
                    self._shared, self.name_gate_metric, self.name_arrangement, self.name_arrangement_weight,
                    self.name_prior_reach)
        return self

    def _run(self, data: HomeData, rng: np.random.Generator) -> None:
        L, Lc = self.n_classes, self.n_concepts
        occ = data.occupancy
        G0, G1 = occ.shape
        free = occ == FREE
        cells = data.cells
        on_free = data.free_flat[cells]
        evidence = class_word_evidence(data.S, data.vocabulary, self._words) if self._uses_words else None
        local = (LocalEvidence(free, cells[on_free], evidence[on_free], self.local_rho, self.local_scale)
                 if self.local_rho > 0 else None)
        data = data.weighted(self.feature_weight, self.word_weight)
        Fo, So = data.F, data.S
        sample = self.completion == "sample"

        simple = SimpleConceptModel(Lc, self.alpha, self.chi, self.beta, self.burn_in, self.init)
        simple.fit_data(data, rng)
        log_theta, log_w = simple.log_theta_, simple.log_w_
        fc, wc = simple.feature_counts_, simple.word_counts_
        class_of_concept, concept_of_class = self._align(wc, data.vocabulary, None)
        self.members_ = self._members(class_of_concept, concept_of_class)

        probs_sum = np.zeros((L, G0, G1))
        cycle_labels = np.full((self.n_cycles, G0, G1), NO_LABEL, dtype=np.int8)
        C = None
        cond = np.full(G0 * G1, NO_LABEL, dtype=np.int8)
        for cycle in range(self.n_cycles):
            # 1. pseudo pi
            if C is None:
                log_pi = np.full(Lc, -np.log(Lc))
            else:
                n_cls = np.bincount(C[free], minlength=L).astype(np.float64)
                mem = self.members_
                n = mem @ (n_cls / np.maximum(mem.sum(axis=0), 1))  # a class's cells shared by its concepts
                log_pi = log_dirichlet(rng, self.alpha + n)
            # 2. C_tmp (Eq. 15, or word-anchored)
            lp = log_pi + concept_log_likelihood(Fo, So, log_theta, log_w)
            if not lp.size:
                zc = np.zeros(0, np.intp)
            elif sample:
                zc = sample_rows(lp, rng.random(lp.shape[0]))
            else:
                zc = np.argmax(lp, axis=1).astype(np.intp)
            if self.condition == "words":
                cls = word_anchored_seeds(evidence, self._image_class_probs(log_pi, Fo, log_theta, class_of_concept),
                                          self.image_weight, rng.random(len(cells)) if sample else None)
            else:
                cls = class_of_concept[zc] if zc.size else zc
            cond = np.full(G0 * G1, NO_LABEL, dtype=np.int8)
            seed = (cls >= 0) & on_free
            cond[cells[seed]] = cls[seed]
            cond = cond.reshape(G0, G1)
            soft = None
            if self.soft_condition:
                agg = self._class_posterior(lp, class_of_concept)
                soft = np.zeros((G0 * G1, L))
                soft[cells[seed]] = agg[seed]
                soft = np.moveaxis(soft.reshape(G0, G1, L), -1, 0)
            # 3. C (Eqs. 16-17)
            probs = self._complete(occ, cond, soft)
            if local is not None:
                probs = local.apply(probs, free)
            probs_sum += probs
            if sample:
                with np.errstate(divide="ignore"):
                    drawn = sample_rows(np.log(probs[:, free].T), rng.random(int(free.sum())))
                C = np.full(occ.shape, NO_LABEL, dtype=np.int8)
                C[free] = drawn
            else:
                C = np.where(free, np.argmax(probs, axis=0), NO_LABEL).astype(np.int8)
            cycle_labels[cycle] = C
            # 4. theta, w given C: a cell joins the best-fitting concept of its class in C
            c_obs = C.reshape(-1)[cells].astype(np.intp)
            mem = self.members_[:, np.maximum(c_obs, 0)].T  # (M, L_c)
            has = mem.any(axis=1) & (c_obs >= 0)
            z = np.where(has, np.argmax(np.where(mem, lp, -np.inf), axis=1), zc) if lp.size else zc
            _, log_theta, log_w, _, fc, wc = sample_parameters(
                rng, z, Fo, So, Lc, self.alpha, self.chi, self.beta, pi=False
            )
            # 5. re-align
            class_of_concept, concept_of_class = self._align(wc, data.vocabulary, concept_of_class)
            self.members_ = self._members(class_of_concept, concept_of_class)

        self.local_evidence_ = local
        self.burn_in_model_ = simple
        mean = probs_sum / self.n_cycles
        self.class_probs_ = mean.astype(np.float32)
        self.entropy_ = np.where(free, entropy(mean, axis=0), 0.0)
        if self.output == "final":
            self.labels_ = C
        else:
            self.labels_ = np.where(free, np.argmax(mean, axis=0), NO_LABEL).astype(np.int8)
        self.cycle_labels_ = cycle_labels
        self.condition_ = cond
        self.log_theta_, self.log_w_ = log_theta, log_w
        self.theta_, self.w_ = np.exp(log_theta), np.exp(log_w)
        self.feature_counts_, self.word_counts_ = fc, wc
        self.class_of_concept_ = class_of_concept
        self.concept_of_class_ = concept_of_class
        self.class_names_ = self._names
        self.class_place_words_ = self._words
        self.vocabulary_ = data.vocabulary
        self.shape_ = occ.shape
        self.occupancy_ = occ
        self.observed_cells_ = cells
        self.place_word_of_class_ = self._class_place_names(wc, data.vocabulary)

    @property
    def _uses_words(self) -> bool:
        return self.condition == "words" or self.local_rho > 0

    def _class_posterior(self, lp: np.ndarray, class_of_concept: np.ndarray) -> np.ndarray:
        """``(M, L)``: the concept posterior ``softmax(lp)`` (``lp`` ``(M, L_c)``) summed over the
        concepts aligned to each class (concepts without a class drop out)."""
        post = np.exp(lp - logsumexp(lp, axis=1, keepdims=True)) if lp.size else lp
        m = class_of_concept >= 0
        return post[:, m] @ np.eye(self.n_classes)[class_of_concept[m]]

    def _image_class_probs(self, log_pi, F, log_theta, class_of_concept) -> np.ndarray | None:
        """``(M, L)``: the class posterior of each observed cell's image features alone, or
        ``None`` when images do not seed."""
        if self.image_weight == 0 or F.shape[0] == 0:
            return None
        return self._class_posterior(log_pi + F @ log_theta.T, class_of_concept)

    def _class_place_names(self, word_counts, vocabulary) -> list[str]:
        names = concept_place_names(word_counts, vocabulary, self._words)
        out = []
        for k in range(self.n_classes):
            c = self.concept_of_class_[k]
            name = names[c] if c >= 0 else ""
            if not name and self.name_fallback:
                name = self._words[k][0]
            out.append(name)
        return out

    def predicted_place_names(self, place_words=None) -> np.ndarray:
        """``(G, G)`` object grid: each free cell's predicted place-name word (``""`` elsewhere).

        The word of a class is the most heard place-name word of its concept
        (``place_word_of_class_``, docs/method.md#place-names). ``place_words`` is ignored: the classes'
        place-name words were given to the constructor.
        """
        self._check_fitted()
        if self.name_probs_ is not None and self.name_columns_.size:
            names = np.asarray(self.vocabulary_, dtype=object)[self.name_columns_]
            best = names[np.argmax(self.name_probs_, axis=1)].reshape(self.shape_)
            return np.where(self.occupancy_ == FREE, best, "").astype(object)
        table = np.asarray(self.place_word_of_class_ + [""], dtype=object)
        return table[np.where(self.labels_ >= 0, self.labels_, self.n_classes)]

    def class_labels(self, place_words=None) -> np.ndarray:
        """``(G, G)`` int16: ``labels_``, already the generator's classes (``place_words`` is ignored)."""
        self._check_fitted()
        return np.asarray(self.labels_, dtype=np.int16)

    def cell_posterior(self) -> np.ndarray:
        """``(G, G, L)`` float64: ``class_probs_`` with the classes last."""
        self._check_fitted()
        return np.moveaxis(self.class_probs_, 0, -1).astype(np.float64)

    def cell_entropy(self) -> np.ndarray:
        """``(G, G)`` float64: ``entropy_``."""
        self._check_fitted()
        return np.asarray(self.entropy_, dtype=np.float64)

    def _word_mass(self) -> np.ndarray:
        """``(G*G, V)``: ``sum_k p(k | cell) wbar_{c(k)}(word)`` with ``p(k | cell)`` = ``class_probs_``
        and ``wbar_c`` the posterior mean of concept ``c``'s words (uniform for a class without a concept)."""
        V = len(self.vocabulary_)
        wbar = word_means(self.word_counts_, self.beta)
        coc = self.concept_of_class_
        per_class = np.where((coc >= 0)[:, None], wbar[np.maximum(coc, 0)], 1.0 / V)  # (L, V)
        probs = self.class_probs_.reshape(self.n_classes, -1).astype(np.float64)
        mass = probs.T @ per_class
        if self.name_probs_ is not None and self.name_columns_.size:
            # naming="cell": the place names share their mass as the cell's name posterior says
            cols = self.name_columns_
            mass[:, cols] = mass[:, cols].sum(axis=1, keepdims=True) * self.name_probs_
        return mass


class SpCoMapGANMRF(SpCoMapGAN):
    """**[beyond the paper]** SpCoMapGAN refined by a Potts MRF over free cells.

    After :class:`SpCoMapGAN`, each free cell's class ``z_i`` gets the unary
    ``gan_weight * log max(p_i(k), prob_floor)`` (the cycle-averaged class
    distribution) plus, on observed cells, ``obs_weight * (F_i . log theta_{c(k)} +
    S_i . log w_{c(k)})`` with ``c(k)`` the concept of class ``k`` (classes without a
    concept take the cell's lowest concept score); the neighbour term is ``gamma`` per
    4-neighbour with the same class, walls and unknown cells block it. Starting from
    the GAN's labels, ``n_mrf_sweeps`` exact checkerboard Gibbs sweeps
    (:class:`PottsSampler`) are run; ``labels_`` is each cell's most frequent class
    over the sweeps after ``mrf_burn_in`` (ties: the GAN's probability).

    Extra args: ``gamma`` (2.1), ``n_mrf_sweeps`` (50), ``mrf_burn_in`` (15),
    ``gan_weight`` (1.0), ``obs_weight`` (1.0), ``prob_floor`` (0.01); every other keyword
    is :class:`SpCoMapGAN`'s.
    Fitted in addition: ``gan_labels_``, ``gan_class_probs_``, ``gan_entropy_`` (the
    SpCoMapGAN output); ``class_probs_`` and ``entropy_`` are the MRF's per-cell class
    frequencies and their entropy.
    """

    def __init__(
        self,
        generator,
        class_place_words=None,
        n_concepts=None,
        alpha: float = 1.0,
        chi: float = 1.0,
        beta: float = 0.1,
        burn_in: int = 100,
        n_cycles: int = 10,
        *,
        class_names=None,
        gamma: float = 2.1,
        n_mrf_sweeps: int = 50,
        mrf_burn_in: int = 15,
        gan_weight: float = 1.0,
        obs_weight: float = 1.0,
        prob_floor: float = 0.01,
        **kwargs,
    ) -> None:
        super().__init__(
            generator, class_place_words, n_concepts, alpha, chi, beta, burn_in, n_cycles,
            class_names=class_names, **kwargs,
        )
        self.gamma = float_param("gamma", gamma, strict=False, maximum=150.0)
        self.n_mrf_sweeps = int_param("n_mrf_sweeps", n_mrf_sweeps, 1)
        self.mrf_burn_in = int_param("mrf_burn_in", mrf_burn_in, 0)
        if self.mrf_burn_in >= self.n_mrf_sweeps:
            raise ValueError(f"mrf_burn_in ({mrf_burn_in}) must be < n_mrf_sweeps ({n_mrf_sweeps})")
        self.gan_weight = float_param("gan_weight", gan_weight, strict=False)
        self.obs_weight = float_param("obs_weight", obs_weight, strict=False)
        self.prob_floor = float_param("prob_floor", prob_floor, maximum=1.0)

    def _run(self, data: HomeData, rng: np.random.Generator) -> None:
        super()._run(data, rng)
        L = self.n_classes
        occ = data.occupancy
        free = occ == FREE
        self.gan_labels_ = self.labels_
        self.gan_class_probs_ = self.class_probs_
        self.gan_entropy_ = self.entropy_
        sampler = PottsSampler(occ, L, self.gamma, dense_cells=np.flatnonzero(free))
        pos_of_dense = np.empty(sampler.N, dtype=np.intp)
        pos_of_dense[sampler.dense_row] = np.arange(sampler.N)  # every free cell is dense
        probs = self.class_probs_.astype(np.float64).reshape(L, -1)[:, sampler.cells].T  # (N, L)
        unary = self.gan_weight * np.log(np.maximum(probs, self.prob_floor))
        on_free = data.free_flat[data.cells]
        if on_free.any():
            wd = data.weighted(self.feature_weight, self.word_weight)
            ll = concept_log_likelihood(wd.F[on_free], wd.S[on_free], self.log_theta_, self.log_w_)
            ll_cls = self.class_scores(ll)
            pos = np.full(occ.size, -1, dtype=np.intp)
            pos[sampler.cells] = np.arange(sampler.N)
            rows = pos[data.cells[on_free]]
            unary[rows] += self.obs_weight * ll_cls
        sampler.set_potentials(np.zeros(L), unary[pos_of_dense])  # rows in dense order
        z = sampler.from_grid(np.where(free, self.gan_labels_, 0))
        counts = np.zeros((sampler.N, L))
        ar = np.arange(sampler.N)
        for s in range(self.n_mrf_sweeps):
            z = sampler.sweep(z, rng)
            if s >= self.mrf_burn_in:
                counts[ar, z] += 1.0
        freq = counts / counts.sum(axis=1, keepdims=True)
        best = np.argmax(freq + 1e-9 * probs, axis=1)
        labels = np.full(occ.size, NO_LABEL, dtype=np.int8)
        labels[sampler.cells] = best
        self.labels_ = labels.reshape(occ.shape)
        cp = np.zeros((L, occ.size))
        cp[:, sampler.cells] = freq.T
        self.class_probs_ = cp.reshape((L,) + occ.shape).astype(np.float32)
        self.entropy_ = np.where(free, entropy(cp, axis=0).reshape(occ.shape), 0.0)
        self.sampler_ = sampler
