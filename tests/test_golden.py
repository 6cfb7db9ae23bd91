"""Golden checksums: the reproduction's text outputs, byte for byte (issue 10's acceptance).

The SHA-256 of every CSV, Markdown and ``claims.json`` file written by ``csmisspec reproduce``
in the default configuration (figures off: they are compared by eye) and in the ``--smoke``
preset, recorded from ``main`` before the pipeline refactor. A change to any of them must come
in a commit that says which numbers changed and why, and updates this table. Changed since:
the large run's files (``samples_large.csv``, ``classes.*``, ``claims.*``, ``summary.md``) when
the large run moved to the vectorised sampler and 10,000 tuples per class (issue 15).
"""

from __future__ import annotations

import dataclasses
import hashlib
from pathlib import Path

import pytest

from csmisspec_theory import ReproductionConfig, reproduce

DEFAULT = {
    "classes.csv": "7ecfa0786bda12002bc1712631350086b86e2c4abc3bf9378757bd6237d48877",
    "exact.csv": "5be3a30e9070f23b9cdaadae9b47501fb730734f647b01a7eb38a6f05e3bc09b",
    "goal_bias.csv": "91cf288489738658c55167a2d0fb902171f5c67d9c94fafad4bbd31fcf602d27",
    "samples.csv": "59fe72219a4dbdb8b1b07d3227eebf5ddb88b5170ce55e12da3497694106f8d8",
    "samples_large.csv": "eddec8f727028b7fe0344a28f70e6af383cea9cd0344e96defdaeeeba08f2d63",
    "table2_entropy.csv": "a032427ea0ffeaf0b77a97211ba08c5ae40311c2a7ac0b5153e801bbc65284e8",
    "table3_regret.csv": "a5c0971ec94c0da65a09c146e133c12593612c1bad78d89d05c161936f4c596d",
    "table4_regret.csv": "0163a8ae5416ccc3c63ebeb9582e8f7511904c5ad084ab80aa04468d8d3697d5",
    "claims.md": "e9098de6fccb1bb1461d543d2ec6868a69c62c24eb6bacc654892f19ccd74de0",
    "classes.md": "423ad8d96de8dcf24d507dd3360fb517edd7426e90e048250ecb938a7daf47be",
    "exact.md": "0800e504d5d606b37836532e0f5b9a200215ce8b4d68cb23201ab3dde5161b97",
    "goal_bias.md": "ff1fba7e0a4d94ba026189a643968bee55f0a3bbf45b1ce50363440a2795b432",
    "summary.md": "6bb3302d33bec3a6f2ba580d719c2ce5275baf553da9169216e8b4d83e5eebd8",
    "table2_entropy.md": "466af5bc644ef8ef023c5b6fdd0507c1963a0b7a24018727977e65776d2146d3",
    "table3_regret.md": "972e592efeb6d4e1abb3827249d23f532895966bb56bde666b994a728d807cb4",
    "table4_regret.md": "04965cfaa7c10f966e7e650484fdf2f21897bb1a06a5e790fc35f32dbe4217d4",
    "claims.json": "124ebda952e3d280b5f541cbc848315e0825a7b2b9e18950abfe98a6ab4ea540",
}

SMOKE = {
    "claims.json": "2d57b2b7a4f7c3fc137d246d4684848feed5a3e6c0e5faeaaec3aa5c57bf4bdf",
    "claims.md": "8540d481a70de3f7c18a04d04238733515a49844fe0c1ef5aafda2df8ce5bc8b",
    "classes.csv": "4371579fb86076c5c86e050e13f02426e731cd5de225f00a2cbb90b6bf9492c8",
    "classes.md": "46f473fc9657c6211a25ddd89a50ed7dba04f89977b58cc517c63fee1b22895d",
    "exact.csv": "2178042dec91ad7b89e0e106ac10705c0a225d59b438eae96e8a59fa0a79bf13",
    "exact.md": "ef3e0a7b2b6f029a920aabaa54c10643381b5b7b7c23becf2cb505f2fe29b7ae",
    "goal_bias.csv": "e43abff0d9a52bd69b6aebd0af61f3eeb1bbf1a0fc2bd9ef694f53eb2123c784",
    "goal_bias.md": "ff1fba7e0a4d94ba026189a643968bee55f0a3bbf45b1ce50363440a2795b432",
    "samples.csv": "bf83640717493f4fef81db92f98b83ed50699f86edefec69cf0ff22ac6a8b66d",
    "samples_large.csv": "b616e5116281a8d1deb6e221a0a06dc343c963f3b578a05a8cf996f5049b588d",
    "summary.md": "8a11e8def3a93bef9013d1b21ce161fccf980b6b0a107dc7340d9920ccf9585a",
    "table2_entropy.csv": "a574345aec2cabd672ee83c55aa6c94c6e3abedb9896bce5ea09a6c2061d9232",
    "table2_entropy.md": "ed43289d496aee816ec4c3389ab945ff6334f4009b6c4b016e8349a88f354856",
    "table3_regret.csv": "9ebe544d6db62d313ae0e37b0ec8069992c45a9f7c82730fe0b113fbc0c1f775",
    "table3_regret.md": "2b590c977b7dc7464d91d64c05d9740d65e9d92cf5a635fe2bb1ee83c51a043b",
    "table4_regret.csv": "b80246e52009073c939874c1d77b23ac52c445b0209c5e535fcc2f347b4aa3a9",
    "table4_regret.md": "a28a3cc35cb30c5f8c0878d222afb1954e38e62517acd5c1c0f2dfac9d4b55b2",
}


def _digests(folder: Path) -> dict[str, str]:
    return {
        p.name: hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.iterdir())
        if p.suffix in (".csv", ".md") or p.name == "claims.json"
    }


@pytest.mark.parametrize(
    ("config", "expected"),
    [
        pytest.param(ReproductionConfig(), DEFAULT, id="default"),
        pytest.param(ReproductionConfig.smoke(), SMOKE, id="smoke"),
    ],
)
def test_reproduction_text_outputs_are_byte_identical(
    tmp_path: Path, config: ReproductionConfig, expected: dict[str, str]
) -> None:
    out = tmp_path / "results"
    reproduce(dataclasses.replace(config, figures=False), out)
    assert _digests(out) == expected
