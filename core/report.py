"""A :class:`~.results.Resection` as the report JSON, or as a surveyor's text report.

The JSON keys listed in the README (section Report JSON) are a contract other programs read;
more may be added, none renamed.  Non-finite numbers (σ with no redundancy) become ``null``.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np

from .i18n import N_, _, pad, translate_message
from .rotation import angle_names, check_convention, check_unit, to_unit
from .snooping import format_checks
from .version import __version__


def clean_json(value):
    """Plain JSON values from numpy ones, non-finite numbers as ``None``.

    Parameters
    ----------
    value : object
        A dict, list, tuple, numpy array or scalar, nested to any depth.

    Returns
    -------
    object
        The same structure of dicts, lists, floats, ints and bools that :func:`json.dumps`
        writes; NaN and ±inf become ``None`` (JSON ``null``).
    """
    if isinstance(value, dict):
        return {k: clean_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean_json(v) for v in value]
    if isinstance(value, np.ndarray):
        return clean_json(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def angles_dict(result, convention: str, unit: str) -> dict:
    names = angle_names(convention)
    values = result.angles(convention, unit)
    return {"convention": convention, "unit": unit, **dict(zip(names, values))}


def to_dict(result, angles: str = "pok", unit: str = "deg") -> dict:
    """The report as a dict of plain JSON values (README, section Report JSON).

    Parameters
    ----------
    result : Resection
        A result of :func:`~.solver.solve`.
    angles : {"pok", "opk"}, optional
        The angle convention of the angles and their σ: φ-ω-κ (default) or ω-φ-κ (README,
        section Conventions).
    unit : {"deg", "rad", "gon"}, optional
        The angle unit, also of the covariance's angle rows and columns.

    Returns
    -------
    dict
        The report's keys (``position``, ``rotation_matrix``, ``angles``, ``sigma0``,
        ``covariance``, ``residuals``, ``pyramid``, ``warnings``, ...): lists, floats, strings;
        numbers that do not exist (σ without redundancy) are ``None``.

    Raises
    ------
    ResectError
        An unknown convention or unit.

    Examples
    --------
    >>> from pathlib import Path
    >>> import resect
    >>> from resect.core import Camera, read_csv, solve, to_dict
    >>> textbook = Path(resect.__file__).parent / "resources" / "examples" / "textbook"
    >>> result = solve(read_csv(textbook / "gcps.csv"), Camera.from_json(textbook / "camera.json"))
    >>> report = to_dict(result, angles="opk", unit="deg")
    >>> report["method"], report["n_used"], [round(v, 2) for v in report["position"]]
    ('collinearity', 4, [39795.45, 27476.46, 7572.69])
    >>> sorted(report["angles"])
    ['convention', 'kappa', 'omega', 'phi', 'unit']
    """
    check_convention(angles)
    check_unit(unit)
    names = angle_names(angles)
    std = result.angles_std(angles, unit)
    px = result.camera.mm_per_pixel
    residuals = []
    v = result.residuals
    flags = _snooping_flags(result.extras.get("snooping"))
    pixel_size = result.camera.pixel_size
    for k, pid in enumerate(result.ids):
        row = {"id": pid, "vx": v[k, 0], "vy": v[k, 1], "v": float(np.hypot(*v[k])), "use": result.roles[k]}
        if px:
            row["v_px"] = float(np.hypot(*v[k])) / px
            row["vx_px"], row["vy_px"] = v[k, 0] / pixel_size[0], v[k, 1] / pixel_size[1]
        row["flag"] = flags.get(pid)
        residuals.append(row)
    used = result.used
    out = {
        "resect_version": __version__,
        "method": result.method,
        "converged": bool(result.converged),
        "iterations": int(result.iterations),
        "n_points": result.n_points,
        "n_used": result.n_used,
        "position": result.position,
        "position_std": result.position_std,
        "rotation_matrix": result.rotation,
        "angles": angles_dict(result, angles, unit),
        "angles_std": {"convention": angles, "unit": unit, **dict(zip(names, std))},
        "sigma0": result.sigma0,
        "sigma0_px": result.sigma0 / px if px else None,
        "rms": {"used_mm": _rms(v[used]), "check_mm": _rms(v[result.check_mask]) if
                result.check_mask.any() else None},
        "parameters": list(result.parameter_names(angles)),
        "covariance": covariance_in_unit(result.elements_covariance(angles), unit),
        "correlation": result.correlation(angles),
        "residuals": residuals,
        "pyramid": _pyramid_dict(result),
        "camera": result.camera.to_dict(),
        "crs": None,
        "frame": "cartesian",
        "position_wgs84": None,
        "enu_origin": None,
        "attitude": None,
        "warnings": [w.to_dict() for w in result.warnings],
    }
    if len(result.alternatives):
        out["alternatives"] = [{"position": C, "rotation_matrix": R} for R, C in result.alternatives]
    out.update(result.extras)
    return clean_json(out)


def _snooping_flags(s):
    """id → ``suspect``, ``affected`` (above the critical value because of the suspect) or
    ``removed`` (by ``--snoop iterate``), from the snooping section; {} without one."""
    if not s:
        return {}
    out = {p["id"]: p.get("flag") for p in s.get("points", ())}
    out.update((pid, "removed") for pid in s.get("removed", ()))
    return out


def _rms(v):
    return float(np.sqrt(np.mean(np.sum(v * v, axis=1)))) if len(v) else None


def covariance_in_unit(cov, unit):
    """The covariance of the six elements with its angle rows and columns in ``unit``.

    Parameters
    ----------
    cov : array_like, shape (6, 6)
        Covariance of Xs, Ys, Zs (m) and three angles (rad).
    unit : {"deg", "rad", "gon"}
        The angle unit of the result.

    Returns
    -------
    numpy.ndarray, shape (6, 6)
        ``cov`` with each angle row and column (the last three) multiplied by the factor from
        radians to ``unit``, so the angle variances by its square.
    """
    s = np.ones(6)
    s[3:] = to_unit(1.0, unit)
    return cov * np.outer(s, s)


def _pyramid_dict(result):
    p = result.pyramid
    if p is None:
        return None
    return {
        "position": p.position,
        "position_std": p.position_std,
        "sigma0": p.sigma0,
        "rotation_matrix": p.rotation,
        "start": p.start,
        "converged": p.converged,
        "difference": p.position - result.position if result.method != "pyramid" else [0.0, 0.0, 0.0],
        "distances": [{"id": pid, "S": s} for pid, s in zip(_used_ids(result), p.distances)],
        "history": {"distances": [h for h in p.distance_history], "centre": [h for h in p.centre_history]},
    }


def _used_ids(result):
    return [pid for pid, u in zip(result.ids, result.used) if u]


def to_json(result, angles: str = "pok", unit: str = "deg") -> str:
    """The report JSON text: :func:`to_dict` indented, UTF-8 characters kept, a final newline.

    Parameters
    ----------
    result : Resection
        A result of :func:`~.solver.solve`.
    angles : {"pok", "opk"}, optional
        The angle convention of the angles and their σ: φ-ω-κ (default) or ω-φ-κ (README,
        section Conventions).
    unit : {"deg", "rad", "gon"}, optional
        The angle unit, also of the covariance's angle rows and columns.

    Returns
    -------
    str
        What ``resect solve --format json`` writes.

    Raises
    ------
    ResectError
        An unknown convention or unit.

    Examples
    --------
    >>> import json
    >>> from pathlib import Path
    >>> import resect
    >>> from resect.core import Camera, read_csv, solve, to_json
    >>> textbook = Path(resect.__file__).parent / "resources" / "examples" / "textbook"
    >>> result = solve(read_csv(textbook / "gcps.csv"), Camera.from_json(textbook / "camera.json"))
    >>> text = to_json(result)
    >>> json.loads(text)["angles"]["convention"], text.endswith("}\\n")
    ('pok', True)
    """
    return json.dumps(to_dict(result, angles, unit), indent=2, ensure_ascii=False) + "\n"


# ------------------------------------------------------------------------------ text
def to_text(result, angles: str = "pok", unit: str = "deg") -> str:
    """A report a surveyor recognises: elements ± σ, σ0, residuals, correlations, iterations.

    Parameters
    ----------
    result : Resection
        A result of :func:`~.solver.solve`.
    angles : {"pok", "opk"}, optional
        The angle convention of the angles and their σ: φ-ω-κ (default) or ω-φ-κ (README,
        section Conventions).
    unit : {"deg", "rad", "gon"}, optional
        The angle unit, also of the covariance's angle rows and columns.

    Returns
    -------
    str
        The text of ``resect solve --format text``: the elements with their σ, σ0, R, the
        residuals, the correlations, the pyramid seed with its iteration history, the warnings.

    Raises
    ------
    ResectError
        An unknown convention or unit.

    Examples
    --------
    >>> from pathlib import Path
    >>> import resect
    >>> from resect.core import Camera, read_csv, solve, to_text
    >>> textbook = Path(resect.__file__).parent / "resources" / "examples" / "textbook"
    >>> result = solve(read_csv(textbook / "gcps.csv"), Camera.from_json(textbook / "camera.json"))
    >>> text = to_text(result, unit="rad")
    >>> print(text.splitlines()[0])  # doctest: +ELLIPSIS
    Resect ... — space resection (collinearity)
    >>> "σ0 = 0.00726 mm" in text
    True
    """
    d = to_dict(result, angles, unit)
    return format_text(d)


def _f(value, fmt):
    """``value`` formatted, or a dash as wide as the format asks for when it does not exist."""
    return format("—", re.match(r"[<>^]?\d*", fmt).group(0)) if value is None else format(value, fmt)


# the report's words that are values (a point's use and flag, the pyramid's start), translated
# in the text report only: marked here for the catalogue
_VALUE_WORDS = (N_("control"), N_("check"), N_("unused"), N_("suspect"), N_("affected"), N_("removed"),
                N_("paper"), N_("trilateration"), N_("restart"), N_("collinearity"), N_("pyramid"))


def format_text(d: dict) -> str:
    """Format a report dict (as :func:`to_dict` makes, or read back from JSON) as text.

    Labels, headings and sentences are in the language of :func:`.i18n.set_language` (English
    by default); the warnings' sentences too, through :func:`.i18n.translate_message`."""
    a, s = d["angles"], d["angles_std"]
    names = d["parameters"][3:]
    unit = a["unit"]
    afmt = {"deg": ".6f", "gon": ".6f", "rad": ".8f"}[unit]
    state = _("converged") if d["converged"] else _("NOT converged")
    lines = [_("Resect {version} — space resection ({method})").format(version=d["resect_version"],
                                                                        method=_(d["method"])),
             _("points: {given} given, {used} used; {state} in {iterations} iterations").format(
                 given=d["n_points"], used=d["n_used"], state=state, iterations=d["iterations"])]
    if d.get("crs"):
        lines.append(_("CRS: {crs}; frame: {frame}").format(crs=d["crs"].get("name") or d["crs"].get("epsg"),
                                                            frame=d.get("frame")))
    units = (d.get("crs_frame") or {}).get("axis_units") or ["metre"] * 3
    enu_std = d.get("position_std_enu")
    lines += ["", _("Exterior orientation"), f"  {pad(_('element'), 8)}{pad(_('value'), 18, '>')}{'σ':>14}"
              + (pad(_("σ (m, E/N/U)"), 16, ">") if enu_std else "")]
    for k, name in enumerate(("Xs", "Ys", "Zs")):
        degrees = str(units[k]).startswith("deg")
        fmt, sym = (".9f", "°") if degrees else (".4f", "m" if str(units[k]).startswith("met") else units[k])
        extra = _f(enu_std[k], ">16.4f") if enu_std else ""
        lines.append(f"  {name:<8}{d['position'][k]:>18{fmt}}{_f(d['position_std'][k], '>14' + fmt)}"
                     f"{extra}  {sym}")
    for name in names:
        lines.append(f"  {name:<8}{a[name]:>18{afmt}}{_f(s[name], '>14' + afmt)}  {unit}")
    formula = "R = Rφ·Rω·Rκ" if a["convention"] == "pok" else "R = Rx(ω)·Ry(φ)·Rz(κ)"
    lines.append("  " + _("angles: {convention} ({formula})").format(convention=a["convention"],
                                                                      formula=formula))
    s0 = d["sigma0"]
    lines.append(f"  σ0 = {_f(s0, '.5f')} mm" + (f" ({d['sigma0_px']:.3f} px)" if d.get("sigma0_px") else ""))
    if d["method"] == "pyramid" and d.get("covariance_source"):
        lines.append("  " + _("σ and correlations: {source}").format(source=d["covariance_source"]))
    w = d.get("position_wgs84")
    if w:
        lines.append("  " + _("WGS 84: lat {lat}°, lon {lon}°, h {h} m (ellipsoidal)").format(
            lat=f"{w['lat']:.9f}", lon=f"{w['lon']:.9f}", h=f"{w['h']:.4f}"))
    ypr = ((d.get("attitude") or {}).get("enu") or {}).get("yaw_pitch_roll")
    if ypr:
        lines.append("  " + _("yaw {yaw}°, pitch {pitch}°, roll {roll}° (relative to North-East-Down at "
                              "the centre; yaw from true north)").format(
            yaw=f"{ypr['yaw']:.6f}", pitch=f"{ypr['pitch']:.6f}", roll=f"{ypr['roll']:.6f}"))
    lines += ["", _("Rotation matrix R (image vectors → ground directions)")]
    for row in d["rotation_matrix"]:
        lines.append("  " + "".join(f"{x:>14.9f}" for x in row))
    pixels = any(r.get("vx_px") is not None for r in d["residuals"])
    lines += ["", _("Image residuals v = observed − computed (mm, and pixels)") if pixels
              else _("Image residuals v = observed − computed (mm)"),
              f"  {pad(_('id'), 10)}{'vx':>11}{'vy':>11}{'|v|':>11}"
              + (f"{'vx px':>9}{'vy px':>9}{'|v| px':>9}" if pixels else "") + "  " + _("use")]
    for r in d["residuals"]:
        in_px = (f"{_f(r.get('vx_px'), '>9.3f')}{_f(r.get('vy_px'), '>9.3f')}{_f(r.get('v_px'), '>9.3f')}"
                 if pixels else "")
        lines.append(f"  {r['id']:<10}{r['vx']:>11.5f}{r['vy']:>11.5f}{r['v']:>11.5f}{in_px}  {_(r['use'])}"
                     + (f"  {_(r['flag'])}" if r.get("flag") else ""))
    corr = d["correlation"]
    pnames = d["parameters"]
    lines += ["", _("Correlation matrix"), "  " + " " * 8 + "".join(f"{n:>8}" for n in pnames)]
    for name, row in zip(pnames, corr):
        lines.append(f"  {name:<8}" + "".join(_f(x, ">8.3f") for x in row))
    p = d.get("pyramid")
    if p:
        lines += ["", _("Pyramid method (seed; start: {start})").format(start=_(p["start"])),
                  "  " + _("distances S_i (m):") + "  " + ", ".join(f"{x['id']}: {x['S']:.3f}"
                                                                    for x in p["distances"])]
        lines.append("  " + _("cosine-law corrections dS per iteration:"))
        for k, h in enumerate(p["history"]["distances"], 1):
            lines.append(f"    {k:>2}  " + "".join(f"{x:>13.4f}" for x in h))
        lines.append("  " + _("centre corrections (dXs, dYs, dZs) per iteration:"))
        for k, h in enumerate(p["history"]["centre"], 1):
            lines.append(f"    {k:>2}  " + "".join(f"{x:>15.6g}" for x in h))
        lines.append("  " + _("centre:") + " " + ", ".join(f"{x:.4f}" for x in p["position"]) +
                     "  " + _("σ (eq. 4):") + " " + ", ".join(_f(x, ".4f") for x in p["position_std"]) + " m")
        if d["method"] != "pyramid":
            lines.append("  " + _("pyramid − adjustment:") + " "
                         + ", ".join(f"{x:.4f}" for x in p["difference"]) + " m")
    lines += format_checks(d)
    if d.get("warnings"):
        lines += ["", _("Warnings")]
        for w in d["warnings"]:
            where = _("point {point}: ").format(point=w["point"]) if w.get("point") else ""
            lines.append(f"  [{w['code']}] {where}{translate_message(w['message'])}")
    return "\n".join(lines) + "\n"
