"""Panel files: a plain-text list of switch rail sections, like CONTACT's ``.slcs``.

One entry a line; ``%`` or ``#`` start a comment (to the end of the line)::

    % 07(009) No.18 switch panel
    name   07009
    unit   m                           % unit of the profile files below (mm by default)
    stock  07009_stock_rail_m.txt      % the stock rail, in its own (inclined) frame
    0.575  07009_switch_rail_w3_m.txt  % s (m from the tip)  section file
    0.768  07009_switch_rail_w4_m.txt

Optional lines: ``gap <mm>`` (machined side to stock gauge face),
``interpolation linear|pchip`` and ``slices <file.slcs>``: the sections of a
CONTACT slices file (:mod:`.slices_file`; positions there in mm along the
track), taken with the ``s file`` lines. Section positions must increase
strictly. Relative paths are relative to the file that names them. Profile
files are read with :func:`turnout_contact.profiles.load_profile` (text, CSV
or Simpack). A ``.slcs`` file alone lacks the stock rail: give it in a panel
file, or as ``stock=`` to :func:`read_slices_panel`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError, ProfileFileError
from ..profiles import load_profile
from .data_panel import INTERPOLATIONS, DataPanel
from .slices_file import looks_like_slices_file, read_slices

KEYWORDS = ("name", "unit", "stock", "gap", "interpolation", "slices")
UNITS = ("mm", "m")


@dataclass
class PanelSource:
    """What a panel file says, before any profile is read: settings, the stock rail file
    and the sections as ``(where, s in m, file, name as written)``, ``where`` being
    ``(file, line)``."""

    path: Path
    settings: dict
    stock: tuple | None = None                  # ((file, line), profile file, name as written)
    sections: list = field(default_factory=list)
    listed: list = field(default_factory=list)  # the slices files named

    def files(self) -> list[Path]:
        """Every file the panel is read from: the panel file, slices files and profiles."""
        out = [self.path, *self.listed]
        if self.stock is not None:
            out.append(self.stock[1])
        out += [f for _, _, f, _ in self.sections]
        return out


def read_panel_file(path, **options) -> DataPanel:
    """A :class:`DataPanel` from a panel file (``options`` override the file's settings)."""
    path = Path(path)
    if looks_like_slices_file(path):
        raise ProfileFileError(path, "a CONTACT slices file lists the switch rail sections but not the stock "
                                     "rail: write a panel file with the lines 'stock <stock rail file>' and "
                                     f"'slices {path.name}' (README: Panel files), or in Python use "
                                     "read_slices_panel(path, stock=...)")
    return _panel(parse_panel_file(path), options)


def read_slices_panel(path, stock, **options) -> DataPanel:
    """A :class:`DataPanel` from a CONTACT slices file and a stock rail (a profile, name or file).

    ``options``: ``unit`` of the slices' profile files (mm by default) and the
    :class:`DataPanel` settings (``name``, ``gap_mm``, ``interpolation``).
    """
    path = Path(path)
    unit = options.pop("unit", "mm")
    source = PanelSource(path, {"name": path.stem, "unit": unit, "gap": 0.0, "interpolation": "linear"})
    _add_slices(source, path, None)
    stock_profile = load_profile(stock, kind="rail", unit=unit)
    return _panel(source, options, stock_profile)


def panel_file_sources(path) -> list[Path]:
    """The files a panel file is read from (itself first), for keys that follow their content.

    A file that cannot be parsed is its own only source (reading it reports the error).
    """
    path = Path(path)
    try:
        if looks_like_slices_file(path):
            source = PanelSource(path, {})
            _add_slices(source, path, None)
            return source.files()
        return parse_panel_file(path).files()
    except (ProfileFileError, InputError):
        return [path]


def parse_panel_file(path) -> PanelSource:
    """The settings and file names of a panel file, checked line by line (no profile read yet)."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()
    except OSError as exc:
        raise ProfileFileError(path, f"cannot read the panel file: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ProfileFileError(path, "not a text file (a panel file is plain UTF-8 text)") from None
    source = PanelSource(path, {"name": path.stem, "unit": "mm", "gap": 0.0, "interpolation": "linear"})
    settings = source.settings
    for lineno, raw in enumerate(lines, start=1):
        text = _strip_comment(raw)
        if not text:
            continue
        key, _, rest = text.partition(" ") if " " in text else text.partition("\t")
        key, rest = key.strip(), rest.strip()
        if key.lower() in KEYWORDS:
            if not rest:
                raise ProfileFileError(path, f"'{key}' needs a value", lineno)
            key = key.lower()
            if key == "stock":
                if source.stock is not None:
                    raise ProfileFileError(path, f"a second 'stock' line (the first is at line "
                                                 f"{source.stock[0][1]})", lineno)
                source.stock = ((path, lineno), _file(path, rest, lineno), rest)
            elif key == "slices":
                _add_slices(source, _file(path, rest, lineno), lineno)
            elif key == "unit":
                if rest.lower() not in UNITS:
                    raise ProfileFileError(path, f"unit {rest!r} unknown (valid: mm, m)", lineno)
                settings["unit"] = rest.lower()
            elif key == "gap":
                settings["gap"] = _number(path, rest, lineno, "gap")
            elif key == "interpolation":
                if rest.lower() not in INTERPOLATIONS:
                    raise ProfileFileError(path, f"interpolation {rest!r} unknown (valid: linear, pchip)", lineno)
                settings["interpolation"] = rest.lower()
            else:
                settings["name"] = rest
            continue
        if not rest:
            raise ProfileFileError(path, f"expected 's file' or a keyword ({', '.join(KEYWORDS)}), "
                                         f"found {text[:40]!r}", lineno)
        s = _number(path, key, lineno, "section position s")
        _add_section(source, (path, lineno), s, _file(path, rest, lineno), rest)
    if source.stock is None:
        raise ProfileFileError(path, "no 'stock <file>' line: the stock rail profile is required")
    if not source.sections:
        raise ProfileFileError(path, "no switch rail sections ('s file' or 'slices file.slcs' lines)")
    return source


def _add_section(source: PanelSource, where: tuple, s: float, file: Path, ref: str) -> None:
    file_path, lineno = where
    if source.sections and s <= source.sections[-1][1]:
        (prev_file, prev_line), prev_s, _, _ = source.sections[-1]
        at = f"line {prev_line}" + ("" if prev_file == file_path else f" of {prev_file.name}")
        raise ProfileFileError(file_path, f"section position s = {s:g} m does not increase ({at} has "
                                          f"s = {prev_s:g} m)", lineno)
    if s < 0:
        raise ProfileFileError(file_path, f"section position s = {s:g} m is before the tip (s >= 0)", lineno)
    source.sections.append((where, s, file, ref))


def _add_slices(source: PanelSource, slices_path: Path, lineno: int | None) -> None:
    """The sections of a CONTACT slices file (positions mm -> m)."""
    if not slices_path.is_file():
        raise ProfileFileError(source.path, f"slices file {str(slices_path)!r} not found", lineno)
    source.listed.append(slices_path)
    for sl in read_slices(slices_path):
        if sl.s_mm < 0:
            raise ProfileFileError(slices_path, f"slice position s = {sl.s_mm:g} mm is before the switch rail "
                                                "tip (s >= 0 from the tip; S_OFFSET shifts the slices)", sl.line)
        _add_section(source, (slices_path, sl.line), sl.s_mm / 1000.0, sl.file, sl.name)


def _panel(source: PanelSource, options: dict, stock=None) -> DataPanel:
    unit = source.settings["unit"]
    if stock is None:
        (where_file, where_line), stock_file, ref = source.stock
        stock = _profile(where_file, where_line, stock_file, ref, unit)
    sections = [(s, _placed_section(f_path, lineno, ref, _profile(f_path, lineno, file, ref, unit), stock))
                for (f_path, lineno), s, file, ref in source.sections]
    kwargs = {"name": source.settings["name"], "gap_mm": source.settings["gap"],
              "interpolation": source.settings["interpolation"]}
    kwargs.update(options)
    try:
        return DataPanel(sections, stock, **kwargs)
    except InputError as exc:
        raise ProfileFileError(source.path, str(exc)) from exc


def _file(panel_path: Path, ref: str, lineno: int) -> Path:
    file = Path(ref)
    return file if file.is_absolute() else panel_path.parent / file


def _strip_comment(line: str) -> str:
    cut = min((i for i in (line.find("%"), line.find("#")) if i >= 0), default=len(line))
    return line[:cut].strip()


def _number(path: Path, text: str, lineno: int, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise ProfileFileError(path, f"{what} {text!r} is not a number", lineno) from None
    if value != value or value in (float("inf"), float("-inf")):
        raise ProfileFileError(path, f"{what} {text!r} is not finite", lineno)
    return value


#: how far (mm) a section's gauge-side end may lie from the stock gauge face (the foot flares ~2 mm)
_EDGE_TOLERANCE_MM = 6.0


def _placed_section(panel_path: Path, lineno: int, ref: str, section, stock):
    """Check that a section is drawn as the convention says: starting at the stock gauge face.

    A switch rail section runs from its running edge, at the stock rail's gauge face, toward
    the field side. One stored the other way round (mirrored) starts far field-side; narrow
    sections are too symmetric for the shape-based orientation check, so check the placement.
    """
    from ..profiles.orientation import ProfileOrientationWarning
    from ..wheelset import gauge_face_y
    edge = gauge_face_y(stock, 16.0)
    if abs(section.domain[0] - edge) <= _EDGE_TOLERANCE_MM:
        return section
    mirrored = section.mirrored()
    if abs(mirrored.domain[0] - edge) <= _EDGE_TOLERANCE_MM:
        import warnings
        warnings.warn(f"{panel_path}, line {lineno}: section {ref!r} starts at y = {section.domain[0]:.2f} mm, "
                      f"not at the stock gauge face (y = {edge:.2f} mm); it looks mirrored and is mirrored back",
                      ProfileOrientationWarning, stacklevel=4)
        return mirrored
    raise ProfileFileError(panel_path, f"section {ref!r} starts at y = {section.domain[0]:.2f} mm: a switch rail "
                           f"section is drawn from the stock gauge face (y = {edge:.2f} mm) toward the field side",
                           lineno)


def _profile(panel_path: Path, lineno: int, file: Path, ref: str, unit: str):
    if not file.is_file():
        raise ProfileFileError(panel_path, f"profile file {ref!r} not found (looked at {file})", lineno)
    return load_profile(file, kind="rail", unit=unit)
