"""The update engine every agent runs its iteration on: one Adam step per objective, eager or the
whole iteration compiled by torch.compile (torch.func's gradients and Adam written out, so the
compiler sees each step whole), with CUDA graphs where the compile mode asks for them.

An agent says what one iteration is (`iteration`: Algorithm 1's lines 10-14 in its order) and
which optimizer each objective steps; the engine decides how each step runs.
"""
from __future__ import annotations

import torch
from torch.func import functional_call, grad_and_value

from . import products
from .buffer import Batch
from .optim import adam_step_, init_adam_state, params_of


def step(optimizer: torch.optim.Optimizer, loss: torch.Tensor) -> None:
    """One gradient step of `optimizer` on `loss`."""
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    optimizer.step()


def loss_of(out):
    """An objective's loss: its output, or that output's first element."""
    return out[0] if isinstance(out, tuple) else out


class Nets(torch.nn.ModuleDict):
    """An agent's nets under one root; calling it calls fn(*args), with whatever parameters
    torch.func.functional_call has swapped in."""

    def forward(self, fn, *args):
        return fn(*args)


class UpdateEngine:
    """`update`, `descend` and `compile_iteration` for an agent with `iteration`, `modules`,
    `actor_due` and `targets_due` (mave/agent.py's ActorCritic)."""

    def init_engine(self, cfg) -> None:
        self.updates = 0
        # compile: the whole iteration as one torch.compile'd function (`update`)
        self.compiled = cfg.compile != "off"
        self.cudagraphs = (self.compiled and self.device.type == "cuda"
                           and torch._inductor.list_mode_options(cfg.compile).get("triton.cudagraphs", False))
        self.k_input = torch.zeros((), device=self.device)
        self.compiled_iteration = None

    def update(self, batch: Batch, k: float) -> dict[str, torch.Tensor]:
        """Algorithm 1 lines 10-14; returns detached losses (no host sync)."""
        actor_due, targets_due = self.actor_due(), self.targets_due()
        if self.compiled:
            iteration = self.compiled_iteration or self.compile_iteration()
            k = self.k_input.fill_(k)  # a device scalar: a float argument would recompile each step
            torch.compiler.cudagraph_mark_step_begin()  # one iteration: CUDA graphs may reuse memory
            with torch.no_grad():  # torch.func takes the gradients inside; nothing outside needs them
                out = iteration(batch, k, actor_due, targets_due)
        else:
            out = self.iteration(batch, k, actor_due, targets_due)
        self.updates += 1
        # copies under CUDA graphs only: a graph's outputs are overwritten by its next replay
        return {name: loss.detach().clone() if self.cudagraphs else loss.detach() for name, loss in out.items()}

    def descend(self, opt_name: str, objective, *args):
        """One Adam step of optimizer `opt_name` on objective(*args), whose loss is its output or
        that output's first element; returns the output.

        Eager: backward and the fused kernel. Compiled: torch.func's gradient of the same objective
        and Adam written out (`adam_step_`), so torch.compile sees the step whole.
        """
        optimizer = getattr(self, opt_name)
        if not self.compiled:
            out = objective(*args)
            step(optimizer, loss_of(out))
            return out
        names = self.param_names[opt_name]

        def loss_and_output(params):
            out = functional_call(self.nets, params, (objective, *args))
            return loss_of(out), out
        grads, (_, out) = grad_and_value(loss_and_output, has_aux=True)(dict(zip(names, params_of(optimizer))))
        adam_step_(optimizer, [grads[name] for name in names], self.adam_scratch[opt_name])
        return out

    def compile_iteration(self):
        """`iteration` compiled whole, after giving every optimiser its state and every parameter a
        name under one root module (what torch.func.functional_call swaps)."""
        mods = self.modules()
        self.nets = Nets({n: m for n, m in mods.items() if isinstance(m, torch.nn.Module)})
        name_of = {p: n for n, p in self.nets.named_parameters()}
        self.param_names, self.adam_scratch = {}, {}
        for n, opt in mods.items():
            if isinstance(opt, torch.optim.Optimizer):
                init_adam_state(opt)
                self.param_names[n] = [name_of[p] for p in params_of(opt)]
                self.adam_scratch[n] = torch.zeros(2, device=self.device)
        # fallback_random: the compiled update draws eager's random numbers, so it computes what eager
        # computes (tests/test_speed.py); cpp_wrapper: the kernels are called from C++, not Python;
        # the products' backend: oneDNN's pass where the run chose it (mave/products.py)
        self.compile_options = {**torch._inductor.list_mode_options(self.cfg.compile), "fallback_random": True,
                                "cpp_wrapper": self.device.type == "cpu", **products.compile_options()}
        # dynamo keeps one cache per function, shared by every agent of the process, and falls back to
        # eager past 8 entries; an agent is one run, so a new one starts the cache afresh
        torch.compiler.reset()
        self.compiled_iteration = torch.compile(self.iteration, fullgraph=True, dynamic=False,
                                                options=self.compile_options)
        return self.compiled_iteration
