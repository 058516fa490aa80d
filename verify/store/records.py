"""The per-case record (``cases/<name>/case.json``): typed, from a run to the report.

``verify.suite.run`` writes one ``CaseRecord`` per case; the report, the overview and the studies
read them back (``CaseRecord.from_json``), so that a report can be assembled from the records
of separate cluster jobs. The JSON starts with its schema version (``SCHEMA``; a record of
another, or of none, is refused naming the file) and holds every field: ``to_json(from_json(d))
== d``, as for the committed records (``reference/report/cases/*/case.json``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from analytic import Specimen, schema
from analytic.configurations import THREE_POINT, is_cantilever
from verify.cases.case_file import Case, CaseError, CasePath
from verify.compare.metrics import CheckResult

SCHEMA = 2  # the form of case.json (``analytic.schema``; docs/output-files.md)
STATUSES = ("pass", "FAIL", "error", "missing")
WITH_FE = ("pass", "FAIL")  # statuses of a case whose FE result exists


@dataclass(frozen=True)
class CaseInputs:
    """What determined a case's FE result: the specimen, and the mesh, solver and support tables
    as the case file wrote them (``Case.inputs()``; the path keys of the solver table checked
    as ``path``)."""

    specimen: Specimen
    mesh: dict[str, Any]
    solver: dict[str, Any]
    path: CasePath
    support: dict[str, Any] = field(default_factory=dict)
    configuration: dict[str, Any] = field(default_factory=dict)  # {}: three-point bending

    @classmethod
    def of(cls, case: Case) -> CaseInputs:
        """The inputs of ``case`` as its case file states them.

        Parameters
        ----------
        case
            The case.

        Returns
        -------
        CaseInputs
            Its specimen, load path and copies of its mesh, solver, support and configuration
            tables.
        """
        return cls(
            case.specimen,
            dict(case.mesh),
            dict(case.solver),
            case.load_path,
            dict(case.support_table),
            dict(case.configuration_table),
        )

    @property
    def configuration_type(self) -> str:
        """``[configuration] type`` ("three-point" when the file has no such table)."""
        return str(self.configuration.get("type", THREE_POINT))

    def to_json(self) -> dict[str, Any]:
        """The inputs as the ``inputs`` object of ``case.json`` (the path is in the solver
        table).

        Returns
        -------
        dict[str, Any]
            ``specimen``, ``mesh``, ``solver``, ``support`` and ``configuration``.
        """
        return {
            "specimen": self.specimen.as_dict(),
            "mesh": self.mesh,
            "solver": self.solver,
            "support": self.support,
            "configuration": self.configuration,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any], where: str = "case.json") -> CaseInputs:
        """The inputs as ``to_json`` wrote them.

        Parameters
        ----------
        data
            The ``inputs`` object of a record.
        where
            The record's file, named in an error.

        Returns
        -------
        CaseInputs
            The inputs, the load path read from the solver table (``CasePath.from_table``).
        """
        solver = dict(data["solver"])
        return cls(
            Specimen.from_dict(dict(data["specimen"])),
            dict(data["mesh"]),
            solver,
            CasePath.from_table(solver, where),
            dict(data["support"]),
            dict(data["configuration"]),
        )


@dataclass(frozen=True)
class CheckRecord:
    """One check's outcome: FE and model values (None when not computed), the error against
    the tolerance of its ``kind`` (rtol, atol or minimum) and the status."""

    label: str
    metric: str
    against: str
    expect: str
    fe: float | None
    model: float | None
    error: float | None
    tolerance: float | None
    kind: str
    status: str
    message: str = ""

    @classmethod
    def of(cls, result: CheckResult) -> CheckRecord:
        """The record of a check's result (non-finite values stored as None).

        Parameters
        ----------
        result
            The check's result.

        Returns
        -------
        CheckRecord
            The record; ``kind`` from the check's tolerance (minimum, rtol or atol).
        """
        c = result.check
        kind = "minimum" if c.minimum is not None else ("rtol" if c.rtol is not None else "atol")
        return cls(
            label=c.label,
            metric=c.metric,
            against=c.against,
            expect=c.expect,
            fe=_num(result.fe),
            model=_num(result.model),
            error=_num(result.error),
            tolerance=_num(result.tolerance),
            kind=kind,
            status=result.status,
            message=result.message,
        )

    @property
    def values(self) -> tuple[float, float] | None:
        """(FE, model) when both were computed."""
        if self.fe is None or self.model is None:
            return None
        return self.fe, self.model

    def to_json(self) -> dict[str, Any]:
        """The check as an object of ``case.json``'s ``checks``.

        Returns
        -------
        dict[str, Any]
            Every field, by name.
        """
        return {
            "label": self.label,
            "metric": self.metric,
            "against": self.against,
            "expect": self.expect,
            "fe": self.fe,
            "model": self.model,
            "error": self.error,
            "tolerance": self.tolerance,
            "kind": self.kind,
            "status": self.status,
            "message": self.message,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> CheckRecord:
        """A check as ``to_json`` wrote it.

        Parameters
        ----------
        data
            The object.

        Returns
        -------
        CheckRecord
            The record (``TypeError`` or ``KeyError`` if a field is missing or of the wrong type).
        """
        return cls(
            label=str(data["label"]),
            metric=str(data["metric"]),
            against=str(data["against"]),
            expect=str(data["expect"]),
            fe=_opt_float(data["fe"]),
            model=_opt_float(data["model"]),
            error=_opt_float(data["error"]),
            tolerance=_opt_float(data["tolerance"]),
            kind=str(data["kind"]),
            status=str(data["status"]),
            message=str(data["message"]),
        )


@dataclass(frozen=True)
class CaseRecord:
    """A case's run: its identity, status, cost, inputs, checks and the FE run's meta data.

    ``inputs`` is None for a case that was not run (status "missing"). ``fe_source`` says where
    the FE curve came from ("solved", "cached" or "reference"; "" without an FE curve) and
    ``fe_output`` the folder of the FE run's files (curve, fields, ParaView series, images;
    "" without), relative to the record's own folder (``stored_path``), so that it resolves
    from any working folder (``fe_folder``); an absolute path, as older records hold, stays
    valid.
    """

    name: str
    study: str
    claim: str
    status: str
    message: str = ""
    traceback: str = ""
    seconds: float | None = None
    cached: bool = False
    inputs: CaseInputs | None = None
    checks: tuple[CheckRecord, ...] = ()
    fe_meta: dict[str, Any] = field(default_factory=dict)
    fe_source: str = ""
    fe_output: str = ""

    @classmethod
    def missing(cls, name: str) -> CaseRecord:
        """The record of a case without one on disk.

        Parameters
        ----------
        name
            The case's name.

        Returns
        -------
        CaseRecord
            Status "missing", no inputs and no checks.
        """
        return cls(name=name, study="", claim="", status="missing", message="no record: not run")

    @property
    def has_fe(self) -> bool:
        """Whether the case's FE result exists (it ran and was compared)."""
        return self.status in WITH_FE

    @property
    def specimen(self) -> Specimen:
        return self._inputs.specimen

    @property
    def path(self) -> CasePath:
        return self._inputs.path

    @property
    def is_cantilever(self) -> bool:
        """Whether the case is a cantilever (its model is not the three-point one)."""
        return is_cantilever(self._inputs.configuration_type)

    @property
    def w_max(self) -> float:
        return self._inputs.path.w_max

    @property
    def _inputs(self) -> CaseInputs:
        if self.inputs is None:
            raise ValueError(f"{self.name}: the record has no inputs (status {self.status})")
        return self.inputs

    def fe_folder(self, record_dir: str | os.PathLike[str]) -> Path | None:
        """The folder of the FE run's files, resolved from the record's folder.

        Parameters
        ----------
        record_dir
            The folder holding the record's ``case.json``.

        Returns
        -------
        Path | None
            The folder (absolute), or None if the record names none.
        """
        return resolved_path(self.fe_output, record_dir)

    def check(self, label: str) -> CheckRecord | None:
        """The check with this label, if the case has it.

        Parameters
        ----------
        label
            The check's label.

        Returns
        -------
        CheckRecord | None
            The check, or None.
        """
        return next((c for c in self.checks if c.label == label), None)

    def to_json(self) -> dict[str, Any]:
        """The record as ``case.json`` holds it, its schema version first.

        Returns
        -------
        dict[str, Any]
            ``schema`` and every field (the inputs and checks as objects).
        """
        return {
            schema.KEY: SCHEMA,
            "name": self.name,
            "study": self.study,
            "claim": self.claim,
            "status": self.status,
            "message": self.message,
            "traceback": self.traceback,
            "seconds": self.seconds,
            "cached": self.cached,
            "inputs": self.inputs.to_json() if self.inputs is not None else None,
            "checks": [c.to_json() for c in self.checks],
            "fe_meta": self.fe_meta,
            "fe_source": self.fe_source,
            "fe_output": self.fe_output,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any], where: str = "case.json") -> CaseRecord:
        """A record as ``to_json`` wrote it (of schema ``SCHEMA``, every field); ``CaseError``
        naming ``where`` if it is not one.

        Parameters
        ----------
        data
            The parsed ``case.json``.
        where
            The record's file, named in an error.

        Returns
        -------
        CaseRecord
            The record.
        """
        wrong = schema.mismatch(data, SCHEMA)
        if wrong is not None:
            raise CaseError(f"{where}: damaged, not used: {wrong}")
        try:
            inputs = data["inputs"]
            return cls(
                name=str(data["name"]),
                study=str(data["study"]),
                claim=str(data["claim"]),
                status=_status(data["status"]),
                message=str(data["message"]),
                traceback=str(data["traceback"]),
                seconds=_opt_float(data["seconds"]),
                cached=_bool(data["cached"]),
                inputs=CaseInputs.from_json(inputs, where) if inputs is not None else None,
                checks=tuple(CheckRecord.from_json(c) for c in data["checks"]),
                fe_meta=dict(data["fe_meta"]),
                fe_source=str(data["fe_source"]),
                fe_output=str(data["fe_output"]),
            )
        except CaseError:
            raise
        except (KeyError, TypeError, ValueError) as err:
            raise CaseError(f"{where}: not a case record: {type(err).__name__}: {err}") from None


def stored_path(folder: str | os.PathLike[str], record_dir: str | os.PathLike[str]) -> str:
    """A folder as a record in ``record_dir`` stores it: relative to ``record_dir``.

    Parameters
    ----------
    folder
        The folder to name (relative to the working folder, or absolute).
    record_dir
        The folder the record is written to.

    Returns
    -------
    str
        The relative path (POSIX separators); ``resolved_path`` turns it back.
    """
    rel = os.path.relpath(Path(folder).resolve(), Path(record_dir).resolve())
    return Path(rel).as_posix()


def resolved_path(stored: str, record_dir: str | os.PathLike[str]) -> Path | None:
    """A folder a record in ``record_dir`` names (``stored_path``), as an absolute path.

    Parameters
    ----------
    stored
        The path as the record holds it: relative to ``record_dir``, or absolute.
    record_dir
        The folder holding the record.

    Returns
    -------
    Path | None
        The resolved folder; None for "".
    """
    if not stored:
        return None
    return (Path(record_dir).resolve() / stored).resolve()


def _status(value: object) -> str:
    if value not in STATUSES:
        raise ValueError(f"status must be one of {STATUSES}, got {value!r}")
    return str(value)


def _bool(x: object) -> bool:
    if not isinstance(x, bool):
        raise TypeError(f"expected true or false, got {x!r}")
    return x


def _num(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def _opt_float(x: object) -> float | None:
    if x is None:
        return None
    if isinstance(x, bool) or not isinstance(x, int | float):
        raise TypeError(f"expected a number or null, got {x!r}")
    return float(x)
