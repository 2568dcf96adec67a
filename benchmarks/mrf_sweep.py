"""Speed of the semantic-mapping samplers (not run by CI).

    PYTHONPATH=src python benchmarks/mrf_sweep.py [--home room1dk5] [--concepts 120]
        [--repeats 5] [--loop-cells N] [--threads 2] [--gan-homes 3] [--skip-gan]

1. **SpCoMapping MRF sweep** on a real SIGVerse map
   (``../shared/data/spcomapping_sigverse/map/<home>.pgm`` + ``.yaml``) with the
   observations of ``<home>/`` (``Ft.csv`` rows at ``Xtx``/``Xty``, x100 floored;
   ``St.csv`` words at ``StXtx``/``StXty``), ``L = 120`` concepts: one vectorised
   checkerboard label sweep (:meth:`PottsSampler.sweep`, median of ``--repeats``)
   against the per-cell Python loop :meth:`PottsSampler.sweep_loop` over the same
   conditionals (one full sweep, or ``--loop-cells`` cells extrapolated to a sweep;
   printed as such). Goal: >= 30x. The parameter update (identical for both) is timed
   separately. Skipped with a message when the shared data is absent.
2. **SpCoMapGAN seconds per home** at G = 64 with a random-init
   ``UNetGenerator(L + 3, L, 64, base_channels=24, max_channels=128)``, ``L = 10``, on
   synthetic four-room homes with ~300 observed cells (``K = 205`` features,
   ``V = 30`` words), default ``burn_in`` and ``n_cycles``.

Map conventions (ROS map_server): row 0 of the image is the top (max y); cell
``(row, col)`` has centre ``x = origin_x + (col + 0.5) * res``,
``y = origin_y + (H - 1 - row + 0.5) * res``. Pixel 254 is free, 0 occupied, 205
unknown (other values: >= 250 free, <= 50 occupied, else unknown). Observations that
fall on a non-free cell are moved to the nearest free cell.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np
import torch
from scipy import sparse

from spcomapgan.completion.networks import ArrayGenerator, UNetGenerator
from spcomapgan.concepts.base import concept_log_likelihood, log_dirichlet, sample_parameters
from spcomapgan.concepts.spcomapgan import SpCoMapGAN
from spcomapgan.concepts.spcomapping import SpCoMapping
from spcomapgan.core.checks import single_thread_blas
from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN
from spcomapgan.sessions.mapping import session_counts
from spcomapgan.ros.mapserver import read_map
from spcomapgan.sessions.grid_frame import GridFrame, place_observations
from spcomapgan.sessions.session import read_session

ROOT = Path(__file__).resolve().parents[1]
SIGVERSE = ROOT.parent / "shared" / "data" / "spcomapping_sigverse"


# --------------------------------------------------------------------------- SIGVerse reading


def read_home(home: str):
    """``(occupancy (H, W), F, S, observed, vocabulary)`` of a SIGVerse home at the map's full
    resolution (the package's map_server and session readers; observations snapped to free cells)."""
    occ_map = read_map(SIGVERSE / "map" / f"{home}.yaml")
    occ = np.asarray(occ_map.occupancy)
    if occ.shape[0] != occ.shape[1]:
        raise ValueError(f"{home}: expected a square map, got {occ.shape}")
    frame = GridFrame(0, 0, 1, occ.shape[0], occ.shape, occ_map.resolution)  # identity: one cell per pixel
    session = read_session(SIGVERSE / home)
    img = place_observations(session.image_xy, occ_map, frame, occ, 1.0, lambda i: session.where("image", i))
    wrd = place_observations(session.word_xy, occ_map, frame, occ, 1.0, lambda i: session.where("word", i))
    F, S, observed, vocab = session_counts(img.cells, session.features, wrd.cells, session.utterances,
                                           occ.shape[0], 100, None)
    return occ, sparse.csr_matrix(F), sparse.csr_matrix(S), observed, vocab


# --------------------------------------------------------------------------- benchmarks


def bench_mrf(args) -> None:
    if not (SIGVERSE / "map" / f"{args.home}.pgm").is_file() or not (SIGVERSE / args.home).is_dir():
        print(f"[mrf] SKIPPED: shared SIGVerse data not found at {SIGVERSE} (home {args.home!r}); "
              "it is only present on the maintainers' machines")
        return
    occ, F, S, observed, vocab = read_home(args.home)
    print(f"[mrf] home {args.home}: map {occ.shape[0]}x{occ.shape[1]}, free cells {int((occ == FREE).sum())}, "
          f"observed cells {int(observed.sum())}, K={F.shape[1]}, V={len(vocab)} ({', '.join(vocab)})")
    t0 = time.perf_counter()
    model = SpCoMapping(n_concepts=args.concepts, n_sweeps=1, random_state=0).fit(occ, F, S, observed, vocab)
    print(f"[mrf] SpCoMapping fit with 1 sweep (setup + init + sweep): {time.perf_counter() - t0:.3f} s")
    sampler = model.sampler_
    z = sampler.from_grid(model.labels_)
    rng = np.random.default_rng(1)
    sampler.sweep(z, rng)  # warm-up
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        z = sampler.sweep(z, rng)
        times.append(time.perf_counter() - t0)
    t_vec = float(np.median(times))

    # the parameter update (pi, theta, w draws and the unary), identical for both samplers
    cells = model.observed_cells_
    Fo = np.asarray(sparse.csr_matrix(F)[cells].toarray(), np.float64)
    So = np.asarray(sparse.csr_matrix(S)[cells].toarray(), np.float64)
    pos = np.flatnonzero(sampler.dense_row >= 0)

    def update():
        n = np.bincount(z, minlength=args.concepts).astype(np.float64)
        log_pi = log_dirichlet(rng, model.alpha + n)
        p = sample_parameters(rng, z[pos], Fo, So, args.concepts, model.alpha, model.chi, model.beta, pi=False)
        sampler.set_potentials(log_pi, concept_log_likelihood(Fo, So, p[1], p[2]))

    update()  # warm-up
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        update()
        times.append(time.perf_counter() - t0)
    t_par = float(np.median(times))

    n_loop = sampler.N if args.loop_cells is None else min(args.loop_cells, sampler.N)
    t0 = time.perf_counter()
    sampler.sweep_loop(z, rng, order="checkerboard", n_cells=n_loop)
    t_loop_part = time.perf_counter() - t0
    t_loop = t_loop_part * sampler.N / max(n_loop, 1)
    how = "one full sweep, measured" if n_loop == sampler.N else (
        f"{n_loop} of {sampler.N} cells measured ({t_loop_part:.3f} s), extrapolated to a sweep")
    print(f"[mrf] L={args.concepts}, {sampler.N} free cells ({sampler.n_dense} with observations)")
    print(f"[mrf] vectorised checkerboard label sweep: {t_vec * 1e3:.2f} ms (median of {args.repeats})")
    print(f"[mrf] per-cell loop label sweep:           {t_loop * 1e3:.1f} ms ({how})")
    print(f"[mrf] parameter update per sweep (both):   {t_par * 1e3:.2f} ms")
    print(f"[mrf] speed-up of the label sweep: {t_loop / t_vec:.0f}x (goal >= 30x); "
          f"of a full sweep incl. parameters: {(t_loop + t_par) / (t_vec + t_par):.0f}x")


def synthetic_home(G: int, rng: np.random.Generator, K: int, V: int, n_classes: int):
    """Four rooms split by walls with doors; ~300 observed cells with room-specific counts."""
    occ = np.full((G, G), UNKNOWN, np.int8)
    m = G // 16
    occ[m : G - m, m : G - m] = OCCUPIED
    occ[m + 1 : G - m - 1, m + 1 : G - m - 1] = FREE
    r, c = int(rng.integers(G // 3, 2 * G // 3)), int(rng.integers(G // 3, 2 * G // 3))
    occ[r, m:G - m] = OCCUPIED
    occ[m:G - m, c] = OCCUPIED
    for a, b in ((r, (m + c) // 2), (r, (c + G - m) // 2), ((m + r) // 2, c), ((r + G - m) // 2, c)):
        occ[a, b] = FREE
    room = np.full((G, G), -1)
    rr, cc = np.mgrid[:G, :G]
    room[(rr < r) & (cc < c)] = 0
    room[(rr < r) & (cc > c)] = 1
    room[(rr > r) & (cc < c)] = 2
    room[(rr > r) & (cc > c)] = 3
    room[occ != FREE] = -1
    cls = rng.choice(n_classes, size=4, replace=False)
    protos = rng.dirichlet(np.full(K, 0.3), size=4)
    free_cells = np.flatnonzero(room.reshape(-1) >= 0)
    obs = rng.choice(free_cells, size=300, replace=False)
    F = np.zeros((G * G, K), np.int32)
    S = np.zeros((G * G, V), np.int32)
    rm = room.reshape(-1)[obs]
    for j in range(4):
        sel = obs[rm == j]
        F[sel] = np.floor(rng.dirichlet(protos[j] * 30, size=sel.size) * 100)
        spoken = sel[rng.random(sel.size) < 0.2]
        S[spoken, cls[j]] = 1  # word cls[j] = the class's place name
        S[spoken, rng.integers(n_classes, V, size=spoken.size)] += 1
    observed = np.zeros(G * G, bool)
    observed[obs] = True
    return occ, F, S, observed


def bench_gan(args) -> None:
    G, L, K, V = 64, 10, 205, 30
    torch.manual_seed(0)
    gen = UNetGenerator(L + 3, L, G, base_channels=24, max_channels=128).eval()
    names = [f"class{k}" for k in range(L)]
    vocab = names + [f"word{j}" for j in range(V - L)]
    rng = np.random.default_rng(0)
    homes = [synthetic_home(G, rng, K, V, L) for _ in range(args.gan_homes + 1)]
    model = SpCoMapGAN(ArrayGenerator(gen), [[n] for n in names], random_state=0)
    model.fit(*homes[0], vocab)  # warm-up
    times = []
    for h in homes[1:]:
        t0 = time.perf_counter()
        model.fit(*h, vocab)
        times.append(time.perf_counter() - t0)
    t_gen = []
    x = torch.zeros(1, L + 3, G, G)
    with torch.no_grad():
        for _ in range(5):
            t0 = time.perf_counter()
            gen(x)
            t_gen.append(time.perf_counter() - t0)
    print(f"[gan] SpCoMapGAN at G={G}, L={L}, burn_in={model.burn_in}, n_cycles={model.n_cycles}, "
          f"UNetGenerator(base 24, max 128), ~300 observed cells: "
          f"{np.mean(times):.3f} s/home (mean of {len(times)}; min {np.min(times):.3f}); "
          f"one generator forward {np.median(t_gen) * 1e3:.1f} ms")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--home", default="room1dk5")
    ap.add_argument("--concepts", type=int, default=120)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--loop-cells", type=int, default=None, help="time the loop on this many cells and extrapolate")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--gan-homes", type=int, default=3)
    ap.add_argument("--skip-gan", action="store_true")
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, torch {torch.__version__}, "
          f"{platform.machine()}, torch threads {args.threads}")
    with single_thread_blas():  # as every fit() does: small products, one BLAS thread
        bench_mrf(args)
    if not args.skip_gan:
        bench_gan(args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
