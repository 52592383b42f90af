"""Network shapes, gradients and the supervised losses learning on a fixed batch."""

import pytest
import torch

from primalctl.core.observation import ObservationSpec
from primalctl.models.config import ModelConfig
from primalctl.models.network import build_network


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("preset", ["small", "paper"])
@pytest.mark.parametrize("pred", [0, 1, 2, 3])
def test_shapes(dim, preset, pred):
    if preset == "paper" and dim == 3 and pred in (1, 3):
        pytest.skip("3D paper preset is heavy; pred 0 and 2 cover it")
    spec = ObservationSpec(dim, 11, pred)
    net = build_network(spec, ModelConfig(preset))
    b = 3
    out = net(torch.zeros((b,) + spec.view_shape), torch.zeros(b, spec.goal_size), net.initial_state(b))
    assert out.logits.shape == (b, 2 * dim + 1)
    assert out.value.shape == (b,) and out.blocking.shape == (b,)
    assert out.state[0].shape == (1, b, net.cfg.size("lstm"))


def test_sizes_come_from_the_spec_and_config():
    spec = ObservationSpec(2, 7, 2)
    net = build_network(spec, ModelConfig("small", conv1=4, lstm=16))
    assert net.encoder.net[0].in_channels == 7 and net.encoder.net[0].out_channels == 4  # 6 + the centre marker
    plain = build_network(spec, ModelConfig("small", centre_channel=0))
    assert plain.encoder.net[0].in_channels == 6
    assert net.lstm.hidden_size == 16
    seq = net.forward_sequence(torch.zeros(5, 2, *spec.view_shape), torch.zeros(5, 2, 3), net.initial_state(2))
    assert seq.logits.shape == (10, 5)


def test_paper_preset_matches_primal_sizes():
    net = build_network(ObservationSpec(2, 11, 0), ModelConfig("paper"))
    convs = [m for m in net.encoder.net if isinstance(m, torch.nn.Conv2d)]
    assert [c.out_channels for c in convs] == [128, 128, 128, 256, 256, 256, 500]
    assert net.lstm.hidden_size == 512 and net.fc1.out_features == 512


def test_a_gradient_reaches_every_parameter():
    spec = ObservationSpec(3, 5, 2)
    net = build_network(spec, ModelConfig("small"))
    out = net.forward_sequence(torch.rand(4, 2, *spec.view_shape), torch.rand(4, 2, 4), net.initial_state(2))
    (out.logits.sum() + out.value.sum() + out.blocking.sum()).backward()
    missing = [n for n, p in net.named_parameters() if p.grad is None or not p.grad.abs().sum() > 0]
    assert not missing


def test_valid_and_blocking_losses_decrease_on_a_fixed_batch():
    torch.manual_seed(0)
    spec = ObservationSpec(2, 5, 0)
    net = build_network(spec, ModelConfig("small"))
    view = (torch.rand(64, *spec.view_shape) > 0.7).float()
    goal = torch.rand(64, 3)
    # learnable labels: a move is valid when the neighbouring cell is free; "blocking" when agents are near
    c = spec.view_size // 2
    nbrs = [(c, c), (c + 1, c), (c - 1, c), (c, c + 1), (c, c - 1)]
    valid = torch.stack([1.0 - view[:, 0, i, j] for i, j in nbrs], dim=1)
    valid[:, 0] = 1.0
    block = (view[:, 1].sum(dim=(1, 2)) > view[:, 1].sum(dim=(1, 2)).median()).float()
    opt = torch.optim.Adam(net.parameters(), lr=3e-3)
    bce = torch.nn.functional.binary_cross_entropy_with_logits
    losses = []
    for _ in range(100):
        out = net(view, goal, net.initial_state(64))
        loss_v, loss_b = bce(out.logits, valid), bce(out.blocking, block)
        losses.append((loss_v.item(), loss_b.item()))
        opt.zero_grad()
        (loss_v + loss_b).backward()
        opt.step()
    assert losses[-1][0] < 0.8 * losses[0][0]
    assert losses[-1][1] < 0.8 * losses[0][1]


@pytest.mark.parametrize("dim", [2, 3])
def test_bf16_inference_casts_once_and_stays_close_to_float32(dim):
    """``for_inference(bf16=True)``: weights, recurrent state and outputs in bfloat16, float32 inputs cast at the
    door, and logits within bfloat16's rounding of the float32 network's (same weights), over two recurrent steps."""
    import copy

    torch.manual_seed(0)
    spec = ObservationSpec(dim, 11 if dim == 2 else 5, 2)
    exact = build_network(spec, ModelConfig("small")).for_inference()
    half = copy.deepcopy(exact).for_inference(bf16=True)
    assert half.dtype == torch.bfloat16 and all(p.dtype == torch.bfloat16 for p in half.parameters())
    b = 16
    views = [(torch.rand((b,) + spec.view_shape) > 0.7).float() for _ in range(2)]
    goals = [torch.randn(b, spec.goal_size) for _ in range(2)]
    s32, s16 = exact.initial_state(b), half.initial_state(b)
    assert s16[0].dtype == torch.bfloat16 and s32[0].dtype == torch.float32
    with torch.inference_mode():
        for view, goal in zip(views, goals, strict=True):
            o32, o16 = exact(view, goal, s32), half(view, goal, s16)
            s32, s16 = o32.state, o16.state
            assert o16.logits.dtype == torch.bfloat16 and o16.state[0].dtype == torch.bfloat16
            scale = o32.logits.abs().max().item()
            assert (o16.logits.float() - o32.logits).abs().max().item() < 0.05 * scale + 0.02
