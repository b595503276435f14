"""Scene files: one TOML document describing a plate, its bath and the FEM mesh.

A scene is the input of ``gelsheets solve``. All quantities are SI. The format::

    [bath]                       # optional; defaults of platetheory.models.Bath
    temperature = 293.0          # T, K
    chemical_potential = 0.0     # mu_e, J/mol
    molar_volume = 1.8e-5        # Omega, m^3/mol
    [plate]                      # required
    shape = "rectangle"          # optional: "rectangle" (default), "disk" or "ellipse"
    length = 1.0e-2              # L1 along x, dry, m (an ellipse: its full axis along x)
    width = 1.0e-2               # L2 along y, dry, m (an ellipse: its full axis along y)
    thickness = 7.0e-4           # h, dry, m
    [[layer]]                    # one or more, bottom first
    thickness_fraction = 0.4     # of h; the fractions sum to 1
    shear_modulus = 1.0e7        # dry G, Pa
    chi = 0.4                    # optional, default 0.4
    fibre_direction = [0.0, 1.0, 0.0]   # optional, dry reference, any length > 0
                                        # (kept to 12 significant digits)
    fibre_stiffness = 10.0              # gamma; fibre_direction and fibre_stiffness go together
    [mesh]                       # optional: fem3d.options.MeshOptions, absent keys its defaults
    elements_per_side = 8        # integer in [1, 512], default 12
    elements_per_layer = 2       # integer in [1, 512], default 1
    element = "hex2"             # "hex2" or "hexs2"
    symmetry = "auto"            # "auto" (quarter where exact), "quarter" or "full"
    tolerance = 0.01             # relative error of the principal curvatures to refine to

A disk gives its ``diameter`` (m) instead of ``length`` and ``width``::

    [plate]
    shape = "disk"
    diameter = 1.0e-2            # dry, m
    thickness = 7.0e-4

A scene that gives ``elements_per_side`` or ``elements_per_layer`` has an
*explicit* mesh: ``gelsheets solve`` solves on it (with error bars) and does not
refine it, whatever the tolerance. Otherwise the mesh is chosen by the
tolerance (``tolerance`` here, ``--tol`` on the command line, or the command's
default), starting from the default mesh.

Every rejection is a :class:`~platetheory.errors.ParameterError` whose ``name``
is the TOML key path of the offending entry: ``plate.length``,
``layer[0].shear_modulus`` (layers are counted from 0, the bottom layer),
``mesh.element``; for a file that cannot be read or parsed it is the file's
name. The valid ranges are those of :mod:`platetheory.models`.
"""

from dataclasses import dataclass, field
import hashlib
import json
import math
import os
from pathlib import Path
import re
import tomllib

from fem3d.options import MeshOptions, check_tolerance
from platetheory.errors import ParameterError
from platetheory.models import PLANFORMS, Bath, GelLayer, LayeredPlate

__all__ = ["Scene", "BUILTIN_SCENES", "read_scene", "parse_scene",
           "builtin_scene", "load_scene", "scene_to_dict", "scene_from_dict", "scene_to_toml", "scene_hash"]

_MAX_FILE_BYTES = 1 << 20
_DIRECTION_DIGITS = 12
_DIRECTION_ZERO = 1e-100
_SCENES_DIR = Path(__file__).resolve().parent / "scenes"

BUILTIN_SCENES = tuple(sorted(p.stem for p in _SCENES_DIR.glob("*.toml")))
"""Names of the scenes shipped in ``comparison/scenes/`` (e.g. ``"appendix_b"``)."""

_BATH_KEYS = ("temperature", "chemical_potential", "molar_volume")
_PLATE_KEYS = ("length", "width", "thickness")
_LAYER_KEYS = ("thickness_fraction", "shear_modulus", "chi", "fibre_direction", "fibre_stiffness")
_MESH_KEYS = ("elements_per_side", "elements_per_layer", "element", "symmetry", "formulation")
_MESH_COUNTS = ("elements_per_side", "elements_per_layer")
_DEFAULT_FORMULATION = MeshOptions().formulation
_TOP_KEYS = ("bath", "plate", "layer", "mesh")


class _Missing:
    def __repr__(self):
        return "<missing>"


_MISSING = _Missing()


@dataclass(frozen=True)
class Scene:
    """A plate in a bath, with the mesh to solve it on.

    Parameters
    ----------
    plate : platetheory.models.LayeredPlate
        Dry geometry (m) and layers, bottom first.
    bath : platetheory.models.Bath
        Solvent bath; its gas constant must be the default (scene files do not set it).
    mesh : fem3d.options.MeshOptions
        The mesh to solve on, or to start refining from.
    explicit_mesh : bool
        The element counts were given: solve on ``mesh`` as it is.
    tolerance : float or None
        Relative error of the principal curvatures to refine to (``[mesh] tolerance``),
        in [1e-5, 0.5]; None leaves it to the command.
    """

    plate: LayeredPlate
    bath: Bath = field(default_factory=Bath)
    mesh: MeshOptions = field(default_factory=MeshOptions)
    explicit_mesh: bool = True
    tolerance: float | None = None

    def __post_init__(self):
        for name, kind in (("plate", LayeredPlate), ("bath", Bath), ("mesh", MeshOptions)):
            if not isinstance(getattr(self, name), kind):
                raise ParameterError(name, getattr(self, name), f"a {kind.__name__}")
        if not isinstance(self.explicit_mesh, bool):
            raise ParameterError("explicit_mesh", self.explicit_mesh, "True or False")
        if self.tolerance is not None:
            object.__setattr__(self, "tolerance", check_tolerance("mesh.tolerance", self.tolerance))
        default_r = Bath().gas_constant
        if self.bath.gas_constant != default_r:
            raise ParameterError("bath.gas_constant", self.bath.gas_constant,
                                 f"{default_r} J/(mol K): scene files cannot set the gas constant")


# ---------------------------------------------------------------- parsing
def _key(prefix, key):
    """Dotted key path; keys that are not bare TOML keys are quoted (one line, unambiguous)."""
    part = key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)
    return f"{prefix}.{part}" if prefix else part


def _table(path, value, allowed, required=()):
    """Check that ``value`` is a table with only ``allowed`` keys and all ``required`` ones."""
    if not isinstance(value, dict):
        raise ParameterError(path, value, f"a table with keys {', '.join(allowed)}")
    for key, item in value.items():
        if key not in allowed:
            raise ParameterError(_key(path, key), item, f"no such key; valid keys: {', '.join(allowed)}")
    for key in required:
        if key not in value:
            where = f"a required key of [{path}]" if path else "a required table"
            raise ParameterError(_key(path, key), _MISSING, where)
    return value


def _number(path, value):
    """A TOML integer or float as a Python float (range checks are left to the models)."""
    valid = "a finite real number"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(path, value, valid)
    try:
        return float(value)
    except OverflowError:
        raise ParameterError(path, value, valid) from None


def _build(prefix, constructor, **kwargs):
    """Call a model constructor, re-raising its ParameterError under the TOML key path."""
    try:
        return constructor(**kwargs)
    except ParameterError as err:
        raise ParameterError(_key(prefix, err.name), err.value, err.valid) from err


def _parse_direction(path, value):
    valid = "three finite reals, not all zero"
    if not isinstance(value, list) or len(value) != 3:
        raise ParameterError(path, value, valid)
    try:
        comps = tuple(_number(path, c) for c in value)
    except ParameterError:
        raise ParameterError(path, value, valid) from None
    if not all(math.isfinite(c) for c in comps) or not any(comps):
        raise ParameterError(path, value, valid)
    return _ray(comps)


def _parse_layer(index, raw):
    path = f"layer[{index}]"
    _table(path, raw, _LAYER_KEYS, required=("thickness_fraction", "shear_modulus"))
    kwargs = {key: _number(_key(path, key), raw[key])
              for key in ("thickness_fraction", "shear_modulus", "chi", "fibre_stiffness") if key in raw}
    if "fibre_direction" in raw:
        if "fibre_stiffness" not in raw:
            # A direction alone would be a layer without fibres: say so instead of ignoring it.
            raise ParameterError(_key(path, "fibre_stiffness"), _MISSING,
                                 f"a fibre stiffness gamma in [0, 1e4], required with {path}.fibre_direction")
        kwargs["fibre_direction"] = _parse_direction(_key(path, "fibre_direction"), raw["fibre_direction"])
    elif "fibre_stiffness" in raw:
        raise ParameterError(_key(path, "fibre_stiffness"), raw["fibre_stiffness"],
                             f"only together with {path}.fibre_direction")
    return _build(path, GelLayer, **kwargs)


def _parse_mesh(raw):
    """``(MeshOptions, explicit, tolerance)`` of a ``[mesh]`` table."""
    _table("mesh", raw, _MESH_KEYS + ("tolerance",))
    options = {key: v for key, v in raw.items() if key != "tolerance"}
    tolerance = None
    if "tolerance" in raw:
        tolerance = check_tolerance("mesh.tolerance", _number("mesh.tolerance", raw["tolerance"]))
    return _build("mesh", MeshOptions, **options), any(k in raw for k in _MESH_COUNTS), tolerance


def _plate_geometry(raw):
    """The :class:`LayeredPlate` geometry keywords of a ``[plate]`` table (``shape``, a disk's ``diameter``)."""
    _table("plate", raw, ("shape", "diameter") + _PLATE_KEYS)
    shape = raw.get("shape", "rectangle")
    if not isinstance(shape, str) or shape not in PLANFORMS:
        raise ParameterError("plate.shape", shape, ", ".join(f'"{p}"' for p in PLANFORMS))
    keys = ("diameter", "thickness") if shape == "disk" else _PLATE_KEYS
    _table("plate", raw, ("shape",) + keys, required=keys)
    geometry = {key: _number(_key("plate", key), raw[key]) for key in keys}
    if shape == "disk":
        geometry["length"] = geometry["width"] = geometry.pop("diameter")
    return {**geometry, "planform": shape}


def _scene_from_document(doc):
    _table("", doc, _TOP_KEYS, required=("plate",))
    bath_raw = _table("bath", doc.get("bath", {}), _BATH_KEYS)
    bath = _build("bath", Bath, **{key: _number(_key("bath", key), v) for key, v in bath_raw.items()})
    geometry = _plate_geometry(doc["plate"])
    layers_raw = doc.get("layer", _MISSING)
    if not isinstance(layers_raw, list) or not layers_raw:
        raise ParameterError("layer", layers_raw, "one or more [[layer]] tables, bottom first")
    layers = tuple(_parse_layer(i, raw) for i, raw in enumerate(layers_raw))
    try:
        plate = LayeredPlate(layers, **geometry)
    except ParameterError as err:
        if err.name == "thickness_fraction":
            name = "layer[*].thickness_fraction"
        elif geometry["planform"] == "disk" and err.name in ("length", "width"):
            name = "plate.diameter"
        else:
            name = _key("plate", {"planform": "shape"}.get(err.name, err.name))
        raise ParameterError(name, err.value, err.valid) from err
    mesh, explicit, tolerance = _parse_mesh(doc["mesh"]) if "mesh" in doc else (MeshOptions(), False, None)
    return Scene(plate=plate, bath=bath, mesh=mesh, explicit_mesh=explicit, tolerance=tolerance)


def parse_scene(text: str, source: str = "<string>") -> Scene:
    """Parse and validate the TOML text of a scene.

    Parameters
    ----------
    text : str
        The TOML document.
    source : str
        Name used for the error when ``text`` is not valid TOML (a file name).

    Returns
    -------
    Scene

    Raises
    ------
    platetheory.errors.ParameterError
        Named after the offending TOML key path (or ``source`` for malformed TOML).

    Examples
    --------
    >>> scene = parse_scene('''
    ... [plate]
    ... length = 2e-2
    ... width = 1e-2
    ... thickness = 7e-4
    ... [[layer]]
    ... thickness_fraction = 0.4
    ... shear_modulus = 1e7
    ... [[layer]]
    ... thickness_fraction = 0.6
    ... shear_modulus = 7e6
    ... ''')
    >>> scene.plate.aspect_ratio, [layer.chi for layer in scene.plate.layers]
    (2.0, [0.4, 0.4])
    >>> parse_scene(scene_to_toml(scene)) == scene
    True
    >>> parse_scene('[plate]\\nlength = 1e-2\\nwidth = 1e-2\\nthickness = 1e-3\\n[[layer]]\\n'
    ...             'thickness_fraction = 1\\nshear_modulus = -5')
    Traceback (most recent call last):
    ...
    platetheory.errors.ParameterError: layer[0].shear_modulus = -5.0 is invalid; valid: finite real in [1, 1e+10] Pa
    """
    if not isinstance(text, str):
        raise TypeError(f"scene text must be str, not {type(text).__name__}")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(source, f"malformed TOML: {exc}", "a TOML 1.0 document") from exc
    except RecursionError:
        raise ParameterError(source, "malformed TOML: nested too deeply", "a TOML 1.0 document") from None
    return _scene_from_document(doc)


def read_scene(path: str | os.PathLike) -> Scene:
    """Read, parse and validate a scene file.

    Parameters
    ----------
    path : str or os.PathLike
        A UTF-8 TOML file of at most 1 MiB.

    Returns
    -------
    Scene

    Raises
    ------
    platetheory.errors.ParameterError
        Named after the file when it cannot be read or is not TOML, otherwise
        after the offending key path (see :func:`parse_scene`).
    """
    name = os.fspath(path)
    valid = "a readable UTF-8 scene file of at most 1 MiB"
    try:
        with open(name, "rb") as f:
            data = f.read(_MAX_FILE_BYTES + 1)
    except (OSError, ValueError) as exc:
        raise ParameterError(name, getattr(exc, "strerror", None) or str(exc), valid) from exc
    if len(data) > _MAX_FILE_BYTES:
        raise ParameterError(name, "larger than 1 MiB", valid)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ParameterError(name, f"not UTF-8 (byte {exc.start})", valid) from exc
    return parse_scene(text, source=name)


def builtin_scene(name: str) -> Scene:
    """The shipped scene ``name`` (one of :data:`BUILTIN_SCENES`).

    Raises
    ------
    platetheory.errors.ParameterError
        If there is no such built-in scene.
    """
    if name not in BUILTIN_SCENES:
        raise ParameterError("scene", name, f"a built-in scene: {', '.join(BUILTIN_SCENES)}")
    return read_scene(_SCENES_DIR / f"{name}.toml")


def load_scene(spec: str | os.PathLike) -> Scene:
    """The scene at path ``spec`` if that file exists, else the built-in scene of that name.

    Parameters
    ----------
    spec : str or os.PathLike
        A scene TOML file, or a name of :data:`BUILTIN_SCENES`.

    Returns
    -------
    Scene

    Examples
    --------
    >>> scene = load_scene("appendix_b")
    >>> scene.plate.thickness, scene.explicit_mesh
    (0.0007, False)

    Raises
    ------
    platetheory.errors.ParameterError
        Named after ``spec`` when it is neither an existing file nor a built-in name.
    """
    spec = os.fspath(spec)
    if os.path.exists(spec):
        return read_scene(spec)
    if spec in BUILTIN_SCENES:
        return builtin_scene(spec)
    raise ParameterError(spec, "no such file", f"a scene file or a built-in scene ({', '.join(BUILTIN_SCENES)})")


# ---------------------------------------------------------------- writing
def _ray(e):
    """Canonical spelling of the direction of ``e``: divided by its largest |component|, 12 digits.

    The largest component becomes exactly +-1 and the others are rounded to
    12 significant digits (below 1e-100 they become 0). This vector is not a
    unit vector, so normalising it, as :class:`~platetheory.models.GelLayer`
    does, and taking the ray again gives it back exactly: writing and
    re-reading a scene is a fixed point.
    """
    scale = abs(max(e, key=abs))
    out = []
    for c in e:
        q = float(f"{c / scale:.{_DIRECTION_DIGITS}g}") + 0.0
        out.append(0.0 if abs(q) < _DIRECTION_ZERO else q)
    return out


def scene_to_dict(scene: Scene) -> dict:
    """The scene as plain data with the structure of its TOML file.

    Every default is written out (bath, ``chi``), a fibre direction is
    written with its largest component scaled to +-1 and the others rounded
    to 12 significant digits, and the mesh counts are written as solved
    (defaults filled in), so equal scenes give equal dicts.

    Parameters
    ----------
    scene : Scene

    Returns
    -------
    dict
        Keys ``bath``, ``plate``, ``layer`` (list, bottom first) and ``mesh``; SI values.
        ``plate`` holds ``shape`` unless the plate is a rectangle, and a disk's
        ``diameter`` in place of ``length`` and ``width``.
    """
    layers = []
    for layer in scene.plate.layers:
        entry = {"thickness_fraction": layer.thickness_fraction, "shear_modulus": layer.shear_modulus,
                 "chi": layer.chi}
        if layer.fibre_direction is not None:
            entry["fibre_direction"] = _ray(layer.fibre_direction)
            entry["fibre_stiffness"] = layer.fibre_stiffness
        layers.append(entry)
    # The formulation is written only when not the default, so the scenes (and hashes) before it stay valid.
    mesh = {key: getattr(scene.mesh, key) for key in _MESH_KEYS
            if (key not in _MESH_COUNTS or scene.explicit_mesh) and (key != "formulation" or
                                                                    scene.mesh.formulation != _DEFAULT_FORMULATION)}
    if scene.tolerance is not None:
        mesh["tolerance"] = scene.tolerance
    plate = scene.plate
    if plate.planform == "disk":
        geometry = {"shape": "disk", "diameter": plate.length, "thickness": plate.thickness}
    else:
        # A rectangle is written without its shape, so the scenes (and hashes) before planforms stay valid.
        geometry = ({} if plate.planform == "rectangle" else {"shape": plate.planform}) | {
            key: getattr(plate, key) for key in _PLATE_KEYS}
    return {
        "bath": {key: getattr(scene.bath, key) for key in _BATH_KEYS},
        "plate": geometry,
        "layer": layers,
        "mesh": mesh,
    }


def scene_from_dict(data: dict) -> Scene:
    """Rebuild a :class:`Scene` from :func:`scene_to_dict` output (the inverse of that function).

    Parameters
    ----------
    data : dict
        Keys ``bath``, ``plate``, ``layer`` and ``mesh`` as written by ``scene_to_dict``.

    Returns
    -------
    Scene
        Equal in content: ``scene_to_dict(scene_from_dict(d)) == d``.

    Raises
    ------
    platetheory.errors.ParameterError
        Named ``scene`` for a malformed dictionary; otherwise a value the
        models reject, named as the models name it.

    Examples
    --------
    >>> scene = builtin_scene("appendix_b")
    >>> scene_from_dict(scene_to_dict(scene)) == scene
    True
    >>> scene_from_dict({"plate": {}})
    Traceback (most recent call last):
    ...
    platetheory.errors.ParameterError: scene = {'plate': {}} is invalid; valid: a scene_to_dict layout (KeyError('layer'))
    """
    if not isinstance(data, dict):
        raise ParameterError("scene", data, "a dict from comparison.scene.scene_to_dict")
    try:
        layers = tuple(GelLayer(**layer) for layer in data["layer"])
        plate = LayeredPlate(layers, **_plate_geometry(data["plate"]))
        mesh = dict(data["mesh"])
        tolerance = mesh.pop("tolerance", None)
        return Scene(plate=plate, bath=Bath(**data["bath"]), mesh=MeshOptions(**mesh),
                     explicit_mesh=all(k in mesh for k in _MESH_COUNTS), tolerance=tolerance)
    except (KeyError, TypeError) as exc:
        raise ParameterError("scene", data, f"a scene_to_dict layout ({exc!r})") from exc


def _toml_value(value):
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(value)


def scene_to_toml(scene: Scene) -> str:
    """The scene as a TOML document that :func:`parse_scene` reads back to the same content.

    Parameters
    ----------
    scene : Scene

    Returns
    -------
    str
    """
    data = scene_to_dict(scene)
    lines = []
    for table in ("bath", "plate"):
        lines.append(f"[{table}]")
        lines += [f"{key} = {_toml_value(v)}" for key, v in data[table].items()]
        lines.append("")
    for layer in data["layer"]:
        lines.append("[[layer]]")
        lines += [f"{key} = {_toml_value(v)}" for key, v in layer.items()]
        lines.append("")
    lines.append("[mesh]")
    lines += [f"{key} = {_toml_value(v)}" for key, v in data["mesh"].items()]
    return "\n".join(lines) + "\n"


def scene_hash(scene: Scene) -> str:
    """SHA-256 (hex) of the scene's content: a cache key for its solution.

    Computed from a canonical JSON of :func:`scene_to_dict` (sorted keys, exact
    float reprs), so it does not depend on comments, key order or defaults
    written out or left implicit in the file.

    Parameters
    ----------
    scene : Scene

    Returns
    -------
    str
        64 lowercase hexadecimal digits.
    """
    canonical = json.dumps({"gelsheets_scene": 1, **scene_to_dict(scene)}, sort_keys=True,
                           separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(canonical.encode("ascii")).hexdigest()
