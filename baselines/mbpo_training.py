"""MBPO's model trainer: a holdout split, the input scaler, per-member rows (a bootstrap where
asked), epochs until the holdout stops improving, best snapshots, and the elites (jannerm/mbpo
mbpo/models/bnn.py `train`, mbpo/algorithms/mbpo.py `_train_model`)."""
from __future__ import annotations

import math

import torch

from mave.engine import step

from .mbpo_ensemble import input_scale


@torch.no_grad()
def holdout_mse(ensemble, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """Each member's mean squared error of its mean prediction on (x, y)."""
    if len(x) == 0:
        return torch.zeros(ensemble.net.members, device=x.device)
    mean, _ = ensemble(x)
    return (mean - y).pow(2).mean((-1, -2))


def holdout_split(n: int, cfg, generator: torch.Generator, device) -> tuple[torch.Tensor, torch.Tensor]:
    """(holdout rows, training rows) of n: `mbpo_holdout_frac` of them, at most `mbpo_holdout_max`."""
    perm = torch.randperm(n, generator=generator, device=device)
    n_hold = min(cfg.mbpo_holdout_max, int(cfg.mbpo_holdout_frac * n))
    return perm[:n_hold], perm[n_hold:]


def member_rows(train: torch.Tensor, cfg, generator: torch.Generator) -> torch.Tensor:
    """(members, rows): each member's training rows, its own resample with `mbpo_bootstrap`
    (drawn once per fit, as bnn.py does), else all of them."""
    members = cfg.mbpo_ensemble
    if cfg.mbpo_bootstrap:
        return train[torch.randint(0, len(train), (members, len(train)), generator=generator, device=train.device)]
    return train.expand(members, -1)


def train_until_stale(ensemble, optimizer, x, y, rows, hold, cfg, generator) -> tuple[int, int]:
    """Epochs of minibatch steps, each member on its own shuffle of its rows, until no member's
    holdout error improved by 1% for `mbpo_patience` epochs or `mbpo_max_updates` is reached.
    With `mbpo_best_snapshot` each member ends at its best holdout epoch's weights, and the first
    epoch counts as an improvement (MBPO's 1e10 start). Returns (epochs, updates)."""
    members, n_train = rows.shape
    layers = list(ensemble.net.parameters())  # per-member weights and biases
    snapshot = [p.detach().clone() for p in layers] if cfg.mbpo_best_snapshot else None
    best = (torch.full((members,), 1e10, device=x.device) if snapshot is not None
            else holdout_mse(ensemble, x[hold], y[hold]))
    cap = cfg.mbpo_max_updates or math.inf
    stale, updates, epochs = 0, 0, 0
    while stale < cfg.mbpo_patience and updates < cap:
        epochs += 1
        shuffle = torch.stack([torch.randperm(n_train, generator=generator, device=x.device)
                               for _ in range(members)])
        order = rows.gather(1, shuffle)
        for i in range(0, n_train, cfg.batch_size):
            idx = order[:, i: i + cfg.batch_size]
            step(optimizer, ensemble.nll(x[idx], y[idx]))
            updates += 1
            if updates >= cap:
                break
        mse = holdout_mse(ensemble, x[hold], y[hold])
        improved = (best - mse) / best.clamp_min(1e-12) > 0.01
        best = torch.where(improved, mse, best)
        if snapshot is not None:
            with torch.no_grad():
                for saved, p in zip(snapshot, layers):
                    saved[improved] = p[improved]
        stale = 0 if bool(improved.any()) else stale + 1
    if snapshot is not None:
        with torch.no_grad():
            for saved, p in zip(snapshot, layers):
                p.copy_(saved)
    return epochs, updates


def fit(ensemble, optimizer, x: torch.Tensor, y: torch.Tensor, cfg, generator: torch.Generator) -> dict:
    """Fit the ensemble on all of (x, y), early-stopped on a holdout; keep the best elites.
    Returns what the authors' code logs of a fit (mbpo.py _train_model: the holdout loss, epochs)."""
    hold, train = holdout_split(len(x), cfg, generator, x.device)
    mean, std = input_scale(x[train])  # on the training rows, as bnn.py fits its scaler
    ensemble.in_mean.copy_(mean)
    ensemble.in_std.copy_(std)
    rows = member_rows(train, cfg, generator)
    epochs, updates = train_until_stale(ensemble, optimizer, x, y, rows, hold, cfg, generator)
    final = holdout_mse(ensemble, x[hold], y[hold])
    ensemble.elites.copy_(torch.argsort(final)[: cfg.mbpo_elites])
    return {"real_rows": len(x), "holdout_rows": len(hold), "epochs": epochs, "updates": updates,
            "elite_holdout_mse": float(final[ensemble.elites].mean()) if len(hold) else None}
