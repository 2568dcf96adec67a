"""Generator / discriminator shapes, spectral norm, completion helpers, hinge loss."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from torch import nn

from spcomapgan.completion.networks import (
    HingeGANLoss,
    PatchDiscriminator,
    UNetGenerator,
    check_condition,
    complete,
    count_parameters,
    has_spectral_norm,
    hinge_d_loss,
    hinge_g_loss,
    overwrite_known,
    predict_labels,
)

L = 5  # classes


def _conditions(n: int, g: int, seed: int = 0) -> torch.Tensor:
    """One-hot condition tensors: random cell states, a few labelled cells."""
    gen = torch.Generator().manual_seed(seed)
    u = torch.rand(n, g, g, generator=gen)
    idx = torch.full((n, g, g), L + 2)  # free unlabelled
    idx[u < 0.2] = L  # occupied
    idx[(u >= 0.2) & (u < 0.35)] = L + 1  # unknown
    seeds = (u >= 0.35) & (u < 0.45)
    idx[seeds] = torch.randint(0, L, (int(seeds.sum()),), generator=gen)
    return torch.nn.functional.one_hot(idx, L + 3).permute(0, 3, 1, 2).float()


def _convs(module: nn.Module) -> list[nn.Module]:
    return [m for m in module.modules() if isinstance(m, (nn.Conv2d, nn.ConvTranspose2d))]


@pytest.mark.parametrize("g", [32, 64, 128, 256])
def test_generator_output_shape_and_depth(g):
    gen = UNetGenerator(L + 3, L, g, base_channels=4, max_channels=16)
    assert gen.depth == int(math.log2(g)) - 1  # down to a 2x2 bottleneck
    out = gen(_conditions(2, g))
    assert out.shape == (2, L, g, g)
    assert out.dtype == torch.float32
    assert torch.isfinite(out).all()


def test_generator_bottleneck_1x1():
    gen = UNetGenerator(L + 3, L, 32, base_channels=4, max_channels=16, bottleneck_size=1)
    assert gen.depth == 5
    x = _conditions(2, 32)
    feats = []
    gen.downs[-1].register_forward_hook(lambda m, i, o: feats.append(o))
    assert gen(x).shape == (2, L, 32, 32)
    assert feats[0].shape[2:] == (1, 1)


@pytest.mark.parametrize("g", [0, 3, 48, 100, 96, 2])
def test_generator_rejects_bad_grid_sizes(g):
    with pytest.raises(ValueError, match="power of two"):
        UNetGenerator(L + 3, L, g)


def test_generator_rejects_wrong_input():
    gen = UNetGenerator(L + 3, L, 32, base_channels=4, max_channels=16)
    with pytest.raises(ValueError, match="channels"):
        gen(torch.zeros(1, L + 2, 32, 32))
    with pytest.raises(ValueError, match="32x32"):
        gen(torch.zeros(1, L + 3, 64, 64))


def test_check_condition():
    check_condition(torch.zeros(2, L + 3, 32, 32), L)
    check_condition(torch.zeros(2, L + 3, 32, 32), L, grid_size=32)
    with pytest.raises(ValueError, match="channels"):
        check_condition(torch.zeros(2, L + 4, 32, 32), L)
    with pytest.raises(ValueError, match="shape"):
        check_condition(torch.zeros(L + 3, 32, 32), L)
    with pytest.raises(ValueError, match="64x64"):
        check_condition(torch.zeros(1, L + 3, 32, 32), L, grid_size=64)


def test_spectral_norm_on_every_conv():
    gen = UNetGenerator(L + 3, L, 64, base_channels=4, max_channels=16)
    disc = PatchDiscriminator(2 * L + 3, base_channels=4, n_layers=3)
    for net in (gen, disc):
        convs = _convs(net)
        assert convs and all(has_spectral_norm(c) for c in convs)
    gen_plain = UNetGenerator(L + 3, L, 64, base_channels=4, max_channels=16, spectral_norm=False)
    assert not any(has_spectral_norm(c) for c in _convs(gen_plain))
    # spectral norm actually bounds the weight: largest singular value ~ 1 after power iterations
    conv = _convs(disc)[1]
    for _ in range(30):
        disc(torch.randn(1, 2 * L + 3, 64, 64))
    w = conv.weight.detach().reshape(conv.weight.shape[0], -1)
    assert torch.linalg.matrix_norm(w, ord=2) == pytest.approx(1.0, rel=0.05)


@pytest.mark.parametrize("g, patches", [(32, 2), (64, 6)])
def test_discriminator_output_shape(g, patches):
    disc = PatchDiscriminator(2 * L + 3, base_channels=4, n_layers=3)
    assert disc(torch.randn(3, 2 * L + 3, g, g)).shape == (3, 1, patches, patches)
    assert count_parameters(disc) > 0


def test_overwrite_known_and_complete():
    x = _conditions(2, 32, seed=1)
    known = (x[:, L] + x[:, L + 1]) > 0.5
    probs = torch.softmax(torch.randn(2, L, 32, 32), dim=1)
    out = overwrite_known(probs, x)
    assert out.shape == probs.shape
    assert torch.equal(out.permute(0, 2, 3, 1)[known], x[:, :L].permute(0, 2, 3, 1)[known])  # zeros
    assert (out.permute(0, 2, 3, 1)[known] == 0).all()
    assert torch.equal(out.permute(0, 2, 3, 1)[~known], probs.permute(0, 2, 3, 1)[~known])
    gen = UNetGenerator(L + 3, L, 32, base_channels=4, max_channels=16).eval()
    c = complete(gen, x)
    s = c.sum(dim=1)
    assert torch.allclose(s[~known], torch.ones_like(s[~known]), atol=1e-5)
    assert (s[known] == 0).all()
    assert torch.allclose(gen.complete(x), c)
    with pytest.raises(ValueError, match="channels"):
        overwrite_known(probs, x[:, 1:])


def test_predict_labels():
    x = _conditions(3, 32, seed=2)
    known = (x[:, L] + x[:, L + 1]) > 0.5
    gen = UNetGenerator(L + 3, L, 32, base_channels=4, max_channels=16)
    gen.train()
    pred = predict_labels(gen, x)
    assert gen.training  # mode restored
    assert pred.shape == (3, 32, 32)
    assert not pred.dtype.is_floating_point
    assert (pred[known] == -1).all()
    free = pred[~known]
    assert ((free >= 0) & (free < L)).all()
    gen.eval()
    with torch.no_grad():
        expected = gen(x).argmax(1)
    assert torch.equal(free, expected[~known])


def test_hinge_loss():
    real, fake = torch.tensor([2.0, 0.5]), torch.tensor([-3.0, 0.0])
    # real: relu(1-2)=0, relu(1-0.5)=0.5 -> 0.25 ; fake: relu(1-3)=0, relu(1+0)=1 -> 0.5
    assert hinge_d_loss(real, fake).item() == pytest.approx(0.75)
    assert hinge_g_loss(fake).item() == pytest.approx(1.5)
    loss = HingeGANLoss()
    assert loss(real, real=True).item() + loss(fake, real=False).item() == pytest.approx(0.75)
    assert loss(fake, real=False, for_discriminator=False).item() == pytest.approx(1.5)
    assert HingeGANLoss.d_loss(real, fake).item() == pytest.approx(0.75)


# --------------------------------------------------------------------------- seed propagation


def _two_rooms(g: int = 16):
    """A g x g free grid split by a wall column with a two-cell door; one seed per side."""
    from spcomapgan.core.grid import FREE, OCCUPIED

    occ = np.full((g, g), FREE, np.int8)
    occ[:, g // 2] = OCCUPIED
    occ[g - 3:g - 1, g // 2] = FREE  # door near the bottom
    cond = np.full((g, g), -1, np.int8)
    cond[1, 1] = 0
    cond[1, g - 2] = 1
    return occ, cond


def test_propagate_seeds_is_the_wall_aware_nearest_seed():
    from spcomapgan.completion.baselines import wall_aware_nearest
    from spcomapgan.completion.conditions import encode_batch
    from spcomapgan.completion.networks import propagate_seeds

    occ, cond = _two_rooms()
    x = torch.from_numpy(encode_batch(occ[None], cond[None], 2))
    feats = propagate_seeds(x, 2)
    assert feats.shape == (1, 3, 16, 16)
    lab = feats[0, :2].argmax(0).numpy()
    ref = wall_aware_nearest(occ, cond)
    free = occ == 0
    assert np.array_equal(lab[free], ref[free])
    # the cell across the wall from seed 0 is nearer to seed 1 through free space
    assert lab[1, 9] == 1
    dist = feats[0, 2].numpy() * 16
    assert dist[1, 1] == 0 and dist[1, 2] == 1
    assert np.all(feats[0, :2].sum(0).numpy()[~free] == 0), "walls get no propagated class"


def test_generator_with_seed_propagation_round_trips(tmp_path):
    from spcomapgan.completion.checkpoint import load_generator, save_checkpoint
    from spcomapgan.completion.networks import UNetGenerator

    torch.manual_seed(0)
    gen = UNetGenerator(5, 2, 16, base_channels=4, max_channels=8, seed_propagation=True)
    x = torch.zeros(2, 5, 16, 16)
    x[:, 4] = 1.0
    x[:, 4, 3, 3] = 0.0
    x[:, 0, 3, 3] = 1.0
    gen.eval()
    out = gen(x)
    assert out.shape == (2, 2, 16, 16)
    path = save_checkpoint(tmp_path / "g.pt", gen, {"class_names": ["a", "b"]})
    loaded, meta = load_generator(path, expected_grid_size=16, expected_classes=["a", "b"])
    assert meta["generator"]["seed_propagation"] is True
    assert torch.allclose(loaded(x), out)


@pytest.mark.parametrize("kind", ["generator", "discriminator"])
def test_inference_copy_gives_the_same_outputs_without_spectral_norm_and_leaves_the_module(kind):
    from spcomapgan.completion.networks import inference_copy

    torch.manual_seed(0)
    if kind == "generator":
        net = UNetGenerator(7, 4, 16, base_channels=4, max_channels=16, seed_propagation=True)
        x = torch.zeros(3, 7, 16, 16)
        x[:, 6] = 1.0  # free and unlabelled
        x[:, 6, 2:5, 2:5], x[:, 1, 2:5, 2:5] = 0.0, 1.0  # a seed
        x[1, 6, 8:, :], x[1, 4, 8:, :] = 0.0, 1.0  # a wall
    else:
        net = PatchDiscriminator(11, base_channels=4, n_layers=2, max_channels=16)
        x = torch.rand(3, 11, 16, 16)
    net.train()
    for _ in range(3):  # power iterations: u and v away from their start
        net(x)
    state = {k: v.clone() for k, v in net.state_dict().items()}
    frozen = inference_copy(net)
    assert net.training and has_spectral_norm(next(m for m in net.modules() if isinstance(m, nn.Conv2d)))
    assert not any(has_spectral_norm(m) for m in frozen.modules())
    assert not frozen.training and not any(p.requires_grad for p in frozen.parameters())
    net.eval()
    with torch.no_grad():
        assert torch.equal(frozen(x), net(x))  # bit for bit
    assert all(torch.equal(state[k], v) for k, v in net.state_dict().items())  # eval forwards change nothing
    plain = UNetGenerator(7, 4, 16, base_channels=4, max_channels=16, spectral_norm=False)
    assert inference_copy(plain) is plain  # nothing to fold
