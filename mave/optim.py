"""The optimiser every net here uses, and its step written out for a compiled update."""
from __future__ import annotations

import torch


def adam(params, lr: float) -> torch.optim.Adam:
    """Adam with the fused kernel: one call per step rather than a dozen ops per tensor.

    Fused and unfused Adam agree to float rounding (tests/test_speed.py).
    """
    return torch.optim.Adam(params, lr=lr, fused=True)


def params_of(optimizer: torch.optim.Optimizer) -> list[torch.Tensor]:
    return [p for group in optimizer.param_groups for p in group["params"]]


def init_adam_state(optimizer: torch.optim.Adam) -> None:
    """The state torch.optim.Adam creates at its first step, created now, so that a compiled
    update can step it in place and a checkpoint holds the same entries either way."""
    for p in params_of(optimizer):
        if p not in optimizer.state:
            optimizer.state[p] = {"step": torch.zeros((), dtype=torch.float32, device=p.device),
                                  "exp_avg": torch.zeros_like(p, memory_format=torch.preserve_format),
                                  "exp_avg_sq": torch.zeros_like(p, memory_format=torch.preserve_format)}


@torch.no_grad()
def adam_step_(optimizer: torch.optim.Adam, grads: list[torch.Tensor], scratch: torch.Tensor) -> None:
    """One step of torch.optim.Adam (Kingma and Ba 2015; no weight decay, no amsgrad) in plain ops,
    in place on the parameters and the optimiser's state, so torch.compile can fuse it.

    `scratch` (2 floats) holds the step's two bias-correction scalars: written there, inductor
    computes them once; left as expressions, it inlines two scalar pows into every vector of 16
    of every parameter's loop, which doubled the step's time.
    """
    (group,) = optimizer.param_groups
    assert not group["weight_decay"] and not group["amsgrad"] and not group["maximize"]
    beta1, beta2 = group["betas"]
    states = [optimizer.state[p] for p in group["params"]]
    for state in states:
        state["step"].add_(1.0)
    step = states[0]["step"]  # every parameter of the group steps together
    scratch[0].copy_(group["lr"] / (1.0 - beta1 ** step))
    scratch[1].copy_((1.0 - beta2 ** step).sqrt())
    step_size, bias_correction2_sqrt = scratch[0], scratch[1]
    for p, g, state in zip(group["params"], grads, states):
        state["exp_avg"].lerp_(g, 1.0 - beta1)
        state["exp_avg_sq"].mul_(beta2).addcmul_(g, g, value=1.0 - beta2)
        denom = state["exp_avg_sq"].sqrt() / bias_correction2_sqrt + group["eps"]
        p.sub_(step_size * state["exp_avg"] / denom)
