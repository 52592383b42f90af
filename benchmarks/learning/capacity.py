"""Can the network learn which moves are valid? A fixed batch of DAgger states, the valid-action loss alone.

Fits three models on the same batch with Adam (lr 3e-3, minibatches of 256) and prints the final valid-action
loss (binary cross-entropy summed over the actions): the `small` encoder with a linear head, the whole
`small` network without the layer norm before its LSTM, and the whole network with it (the default).
docs/training.md and docs/results.md quote its numbers. Usage: python benchmarks/learning/capacity.py [STEPS]
"""

import sys

import torch
import torch.nn.functional as F

from primalctl.config import load_config
from primalctl.core.observation import ObservationSpec
from primalctl.models.config import ModelConfig, TrainConfig
from primalctl.models.losses import make_batch
from primalctl.models.network import Encoder, build_network
from primalctl.models.trainer import Trainer


def dagger_batch():
    cfg = load_config(TrainConfig, {"workers": 16, "rollout": 32, "il_prob": 1.0, "il_mode": "dagger",
                                    "world": {"distribution": "uniform", "size": 10, "density": 0.1, "agents": 4,
                                              "max_steps": 64}})
    tr = Trainer(cfg, "/tmp/primalctl-capacity", device="cpu", logs=False)
    segs, _ = tr.collector.collect()
    b = make_batch(segs, cfg.gamma, tr.device)
    real = b.mask.flatten() > 0
    return b.view.flatten(0, 1)[real], b.goal.flatten(0, 1)[real], b.valid.flatten(0, 1)[real]


def fit(forward, params, valid, steps):
    opt = torch.optim.Adam(params, 3e-3)
    for _ in range(steps):
        idx = torch.randint(len(valid), (256,))
        loss = F.binary_cross_entropy_with_logits(forward(idx), valid[idx], reduction="none").sum(1).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    return loss.item()


def main(steps: int = 300) -> None:
    torch.set_num_threads(1)
    torch.manual_seed(0)
    view, goal, valid = dagger_batch()
    spec = ObservationSpec(2, 11, 0)
    enc, head = Encoder(spec, ModelConfig("small").resolved()), torch.nn.Linear(116, 5)
    print("encoder + linear head:", fit(lambda i: head(enc(view[i])), [*enc.parameters(), *head.parameters()],
                                        valid, steps))
    for norm in (0, 1):
        torch.manual_seed(0)
        net = build_network(spec, ModelConfig("small", layer_norm=norm))
        state = net.initial_state(256)
        print(f"whole network, layer_norm {norm}:",
              fit(lambda i, net=net, state=state: net(view[i], goal[i], state).logits, list(net.parameters()),
                  valid, steps))


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 300)
