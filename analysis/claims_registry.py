"""The paper's claims as docs/CLAIMS.md tests them: each claim's words, where the paper makes it, whether
it is about late training, and the test that decides it. Which arms each row compares is data: the
grid file's comparisons (sweeps/grids/evidence.yaml, analysis/claims_plan.py)."""
from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path


PROFILE = "evidence"
GRID = Path(__file__).resolve().parent.parent / "sweeps" / "grids" / "evidence.yaml"
MIN_RUNS_VERDICT = 3  # per arm
REPS = 20_000
PAPER_BUDGET = "1M-3M steps, as the paper's curves"
OFFLINE_TOLERANCE = 0.1  # "keeps its T1 performance": the off-line change within -10% of the return at T1


class Verdict(StrEnum):
    """What a row's test decided, set where the test is made: the kind of its verdict, whose words
    add the particulars (its budget, the runs too few, what the runs show instead)."""
    REPRODUCED = "reproduced"
    CONTRADICTED = "contradicted"
    NOT_REPRODUCED = "not reproduced"  # claim 9: neither a tiny share of MBPO's cost nor above it
    UNDECIDED = "undecided at this budget"  # a claim about late training, its interval across 0
    NOT_SHOWN = "not shown"  # any other claim's interval across 0: it shows nothing either way
    TOO_FEW = "too few runs"
    NOT_RUN = "not run"
    NOT_TESTABLE = "not testable"  # claim 7 where SAC does not overestimate
    NO_LEVEL = "the paper states no error level to test"
    NO_BENCH = "no bench record"
    RAISES = "raises it"  # a question with no direction (claim N): above 0, below 0, neither
    LOWERS = "lowers it"
    NOT_MOVED = "not shown to move it"


DECIDED = (Verdict.REPRODUCED, Verdict.CONTRADICTED)


@dataclass(frozen=True)
class Claim:
    number: str
    text: str
    where: str
    late: bool  # about late training: an interval covering 0 is "undecided at this budget"
    # the test that decides it (claims_plan.TESTS): compare (two arms' final returns), spread, level
    # (a number the paper gives), offline (the paired change after T1), q_bias, model, cost (make bench)
    test: str = "compare"
    direction: int = +1  # the sign the claim gives the first arm minus the second
    ablation: bool = False  # the first arm is claimed below: a row says so where it never learned
    # a question with no direction (what a reading changes): the verdicts for above 0, below 0, neither
    outcomes: tuple[Verdict, Verdict, Verdict] | None = None


CLAIMS = {
    "1": Claim("1", "MAVE's return is above {b}'s late in training", "Figure 2, Section 6.1", True),
    "2": Claim("2", "MAVE's seed-to-seed spread is smaller than {b}'s late in training", "Section 6.1", True,
               "spread", -1),
    "3": Claim("3", "MAVE reaches {n} on {task}", "Figure 2, Section 6.1", True, "level"),
    "4": Claim("4", "TD3 is the worst: below {b}", "Section 6.1", True, direction=-1),
    "5": Claim("5", "MAVE-P keeps its T1 performance off-line", "Figure 2, Appendix H", True, "offline"),
    "5b": Claim("5b", "MAVE-P reaches 3,500 off-line on Hopper", "Appendix H", True, "level"),
    "6": Claim("6", "{b} is below MAVE", "Figure 4, Appendix I", True, direction=-1, ablation=True),
    "7": Claim("7", "the model-based target avoids overestimation: MAVE's Q overestimates less than SAC's",
               "abstract, Theorem 2", False, "q_bias", -1),
    "8": Claim("8", "the learned models are accurate where the target queries them",
               "Theorem 2 (delta, xi)", False, "model"),
    "9": Claim("9", "the model term costs tiny computation next to MBPO's rollouts", "Section 4.3", False, "cost"),
    "H": Claim("H", "MAVE's plateau at k = 1 goes away with {b}", "the harness's own finding", False),
    "N": Claim("N", "the exploration noise read as a variance (std 0.447) moves {b}", "Section 6, Table 1", False,
               outcomes=(Verdict.RAISES, Verdict.LOWERS, Verdict.NOT_MOVED)),
}
POLICIES = {"sac": "the paper's clipped Normal", "sac-squashed": "the squashed policy"}


