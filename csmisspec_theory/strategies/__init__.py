"""Hypothesis strategies for property-testing reward learners under choice-set misspecification.

Import them in your own tests (this module needs ``hypothesis``, from the ``strategies``
extra: ``pip install 'csmisspec-theory[strategies]'``):

```python
from hypothesis import given
from csmisspec_theory import classify
from csmisspec_theory.strategies import choice_set_pairs

@given(choice_set_pairs("B3"))
def test_my_learner(pair):
    assert str(classify(pair.robot, pair.human, pair.reward).code) == "B3"
```

Every strategy follows hypothesis's API style: plural names, keyword-only options, strategies as
arguments where a value would be too rigid, and ``hypothesis.errors.InvalidArgument`` for
requests that cannot be met. Pairs of a class are *constructed* from the class's definition, not
filtered through the classifier, so they are an independent check of it.
"""

from __future__ import annotations

from csmisspec_theory.errors import require

require("hypothesis", "strategies", "the hypothesis strategies")

from csmisspec_theory.strategies._formal import (  # noqa: E402
    ChoiceSetPair,
    choice_set_pairs,
    choice_sets,
    feature_matrices,
    priors,
    rewards,
)
from csmisspec_theory.strategies._grid import gridworlds, lava_grids, lava_values  # noqa: E402

__all__ = [
    "ChoiceSetPair",
    "choice_set_pairs",
    "choice_sets",
    "feature_matrices",
    "gridworlds",
    "lava_grids",
    "lava_values",
    "priors",
    "rewards",
]
