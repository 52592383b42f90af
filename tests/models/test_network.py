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
