"""Load a reproduction's output folder back: its CSV tables as DataFrames, its claims as records.

:func:`load_results` reads what :func:`~csmisspec_theory.reproduction.reproduce` (or
``csmisspec reproduce --out FOLDER``) wrote: every ``*.csv`` table (``samples.csv``,
``classes.csv``, ``table2_entropy.csv``...) as a :class:`pandas.DataFrame` with the floats read
back to the last bit, ``claims.json`` as :class:`~csmisspec_theory.reproduction.claims.Claim`
records and ``metadata.json`` as a dict. pandas comes with the ``sweep`` extra.
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from csmisspec_theory.errors import InvalidArgumentError, MissingFileError, require
from csmisspec_theory.reproduction.claims import Claim
from csmisspec_theory.validation import as_path

if TYPE_CHECKING:
    import os

__all__ = ["LoadedResults", "load_results"]


@dataclass(frozen=True)
class LoadedResults:
    """A reproduction folder, read back.

    Attributes:
        folder: The folder read.
        tables: Every CSV table by its file stem (``"samples"``, ``"classes"``...), each a
            ``pandas.DataFrame`` (typed ``Any``: pandas is optional and untyped here).
        claims: The claims C1–C9 by id, as :class:`Claim` records.
        metadata: ``metadata.json`` (versions, configuration, timings), or ``{}`` if absent.
    """

    folder: Path
    tables: Mapping[str, Any]
    claims: Mapping[str, Claim]
    metadata: Mapping[str, Any]

    @property
    def samples(self) -> Any:
        """The per-tuple table ``samples.csv``.

        Raises:
            MissingFileError: If the folder has no ``samples.csv``.
        """
        if "samples" not in self.tables:
            raise MissingFileError(f"{self.folder} has no samples.csv")
        return self.tables["samples"]


def _json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InvalidArgumentError(f"{path} is not valid JSON: {exc}") from None
    except OSError as exc:
        raise InvalidArgumentError(f"{path} cannot be read: {exc.strerror or exc}") from None


def _claim(key: str, record: object, path: Path) -> Claim:
    if not isinstance(record, dict) or "claim" not in record or "holds" not in record:
        raise InvalidArgumentError(f"{path}: the record of {key!r} is not a claim record")
    return Claim(
        id=key,
        statement=str(record["claim"]),
        kind=str(record.get("kind", "")),
        statistic=str(record.get("statistic", "")),
        value=record.get("value"),
        n=record.get("n"),
        holds=record["holds"],
        parts=record.get("parts"),
        diagnostic=record.get("with_opposite_sign_convention"),
        paper=record.get("paper"),
        note=record.get("note"),
    )


def load_results(folder: str | os.PathLike[str]) -> LoadedResults:
    """Read a reproduction's output folder back.

    Args:
        folder: The folder ``reproduce`` wrote (``--out``).

    Returns:
        The :class:`LoadedResults`: the tables, the claims (their ``holds`` and ``why`` as in
        ``claims.md``) and the metadata.

    Raises:
        InvalidTypeError: If ``folder`` is not a path.
        MissingFileError: If the folder does not exist or has no ``claims.json``.
        InvalidArgumentError: If it is not a folder, or a file in it is not the format the
            reproduction writes.
        MissingExtraError: If pandas is not installed (``pip install 'csmisspec-theory[tables]'``).

    Examples:
        >>> results = load_results("out")  # doctest: +SKIP
        >>> results.claims["C3"].holds, len(results.samples)  # doctest: +SKIP
        (True, 60)
    """
    path = as_path(folder, "folder")
    require("pandas", "tables", "load_results")
    pd = importlib.import_module("pandas")

    if not path.exists():
        raise MissingFileError(f"no such reproduction folder: {str(path)!r}")
    if not path.is_dir():
        raise InvalidArgumentError(f"{str(path)!r} is a file, not a reproduction folder")
    claims_path = path / "claims.json"
    if not claims_path.is_file():
        raise MissingFileError(f"{str(path)!r} has no claims.json: is it a reproduction folder?")
    records = _json(claims_path)
    if not isinstance(records, dict):
        raise InvalidArgumentError(f"{claims_path} must map claim ids to records")
    claims = {key: _claim(key, rec, claims_path) for key, rec in records.items()}
    meta_path = path / "metadata.json"
    metadata = _json(meta_path) if meta_path.is_file() else {}
    tables: dict[str, Any] = {}
    # pandas 3 parses floats to the last bit by default (and deprecates the option).
    exact: dict[str, Any] = (
        {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    )
    for csv in sorted(path.glob("*.csv")):
        try:
            tables[csv.stem] = pd.read_csv(csv, **exact)
        except (UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
            raise InvalidArgumentError(f"{csv} is not a readable CSV table: {exc}") from None
    return LoadedResults(path, tables, claims, metadata)
