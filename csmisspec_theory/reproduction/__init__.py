"""The paper's reproduction as a small package, and the experiment engine it runs on.

* :mod:`~csmisspec_theory.reproduction.config`: :class:`ReproductionConfig` (the one home of
  every option's default and help) and the paper's reported numbers;
* :mod:`~csmisspec_theory.reproduction.setup`, :mod:`~csmisspec_theory.reproduction.runs`,
  :mod:`~csmisspec_theory.reproduction.exact`: worlds, randomised runs, goal bias, exact mode;
* :mod:`~csmisspec_theory.reproduction.claims`: the claims C1–C9 as registered functions;
* :mod:`~csmisspec_theory.core.statistics`, :mod:`~csmisspec_theory.reproduction.tables`,
  :mod:`~csmisspec_theory.reproduction.report`, :mod:`~csmisspec_theory.core.formats`:
  the outputs;
* :mod:`~csmisspec_theory.reproduction.run`: :func:`reproduce`, which chains them;
* :mod:`~csmisspec_theory.reproduction.scripts`: scaffolding of the experiments
  (``csmisspec_theory.experiments``).
"""

from csmisspec_theory.reproduction.claims import (
    CLAIMS,
    Claim,
    ClaimInputs,
    decide_claims,
    register_claim,
)
from csmisspec_theory.reproduction.config import PAPER, ReproductionConfig, ReproductionResult
from csmisspec_theory.reproduction.exact import ExactSummary, exact_enumeration
from csmisspec_theory.reproduction.loading import LoadedResults, load_results
from csmisspec_theory.reproduction.run import STAGES, FigureData, figure_data, reproduce
from csmisspec_theory.reproduction.runs import (
    GoalBiasWorldCheck,
    RandomizedRun,
    check_goal_bias_world,
    goal_bias_tuple,
    run_randomized,
)
from csmisspec_theory.reproduction.scripts import (
    nonnegative_int,
    run_script,
    script_config,
    script_parser,
    write_table,
)
from csmisspec_theory.reproduction.setup import (
    WorldSetup,
    evaluate_setup,
    pair_masks,
    setup_from_master,
    setup_world,
)

__all__ = [
    "CLAIMS",
    "PAPER",
    "STAGES",
    "Claim",
    "ClaimInputs",
    "ExactSummary",
    "FigureData",
    "GoalBiasWorldCheck",
    "LoadedResults",
    "RandomizedRun",
    "ReproductionConfig",
    "ReproductionResult",
    "WorldSetup",
    "check_goal_bias_world",
    "decide_claims",
    "evaluate_setup",
    "exact_enumeration",
    "figure_data",
    "goal_bias_tuple",
    "load_results",
    "nonnegative_int",
    "pair_masks",
    "register_claim",
    "reproduce",
    "run_randomized",
    "run_script",
    "script_config",
    "script_parser",
    "setup_from_master",
    "setup_world",
    "write_table",
]
