"""gnssray: GNSS reception from lidar voxel maps and satellite orbits, in Python.

numpy in and out; positions are ECEF metres (WGS84), geodetic positions are latitude and
longitude in degrees and ellipsoidal height in metres; times are numpy ``datetime64`` in UTC
(or ISO 8601 strings). ``gnssray.forecast`` returns an ``xarray.Dataset`` with dims
(point, altitude, time) and the variables of the CLI's forecast.csv. Errors are the library's:
``InputError`` (bad input data, a ``ValueError``), ``ConfigurationError`` (a bad parameter, a
``ValueError``), ``ProcessingError`` (a request the data cannot honour), all ``gnssray.Error``.
See docs/python.md.
"""

from __future__ import annotations

import os
from typing import Iterable, Optional, Sequence, Union

import numpy as np

from . import _gnssray
from ._gnssray import ConfigurationError, Error, InputError, Plan, ProcessingError

__all__ = [
    "Map",
    "Orbits",
    "Plan",
    "sky",
    "forecast",
    "time_series",
    "signal_models",
    "geodetic_to_ecef",
    "Error",
    "InputError",
    "ConfigurationError",
    "ProcessingError",
    "CLASS_NAMES",
]
__version__ = _gnssray.__version__

#: Values of the forecast's ``class`` variable, in code order (0 red ... 3 grey).
CLASS_NAMES = ("red", "yellow", "green", "grey")

PathLike = Union[str, "os.PathLike[str]"]


def _describe(a: np.ndarray) -> str:
    return f"an array of dtype {a.dtype} and shape {a.shape}"


def _float_array(name: str, value, shape: str, ndim: int, columns: Optional[int] = None) -> np.ndarray:
    """`value` as a C-contiguous float64 array (no copy when it already is one).

    Raises ValueError naming the argument, the expected shape and dtype and what was given.
    """
    try:
        a = np.asarray(value)
    except Exception as e:  # ragged lists and the like
        raise ValueError(f"{name}: expected a float64 array of shape {shape}, got {type(value).__name__} ({e})") from None
    if a.dtype.kind not in "fiu" or not np.can_cast(a.dtype, np.float64, "safe"):
        raise ValueError(f"{name}: expected a float64 array of shape {shape}, got {_describe(a)}")
    if a.ndim != ndim or (columns is not None and a.shape[-1] != columns):
        raise ValueError(f"{name}: expected a float64 array of shape {shape}, got {_describe(a)}")
    return np.ascontiguousarray(a, dtype=np.float64)


def _rays(origins_ecef, directions, max_range_m):
    o = _float_array("origins_ecef", origins_ecef, "(N, 3) (ECEF m)", 2, 3)
    d = _float_array("directions", directions, "(N, 3) (ECEF, any non-zero length)", 2, 3)
    if d.shape[0] != o.shape[0]:
        raise ValueError(f"directions: expected shape ({o.shape[0]}, 3) like origins_ecef, got {d.shape}")
    r = None
    if max_range_m is not None:
        r = _float_array("max_range_m", max_range_m, f"({o.shape[0]},) (m)", 1)
        if r.shape[0] != o.shape[0]:
            raise ValueError(f"max_range_m: expected shape ({o.shape[0]},) like origins_ecef, got {r.shape}")
    return o, d, r


def _gpst_ns(name: str, times) -> np.ndarray:
    """GPST nanoseconds of `times`: datetime64 (UTC), ISO 8601 strings, or one of either."""
    if isinstance(times, (str, np.datetime64)):
        times = [times]
    a = np.asarray(times)
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"{name}: expected a non-empty 1-D array of datetime64 (UTC) or ISO 8601 strings, got {_describe(a)}")
    if a.dtype.kind == "M":
        return _gnssray._unix_ns_to_gpst_ns(np.ascontiguousarray(a.astype("datetime64[ns]").view(np.int64)))
    if a.dtype.kind in "UO":
        return np.array([_gnssray._parse_time(str(t)) for t in a], dtype=np.int64)
    raise ValueError(f"{name}: expected a 1-D array of datetime64 (UTC) or ISO 8601 strings, got {_describe(a)}")


def _datetime64(gpst_ns: np.ndarray) -> np.ndarray:
    return _gnssray._gpst_ns_to_unix_ns(np.ascontiguousarray(gpst_ns, dtype=np.int64)).view("datetime64[ns]")


def time_series(start: str, end: str, step: str = "10min") -> np.ndarray:
    """Epochs start, start + step, ... end inclusive (datetime64[ns], UTC), exactly as the CLI's
    ``--start/--end/--step`` (step like "30s", "10min", "2h")."""
    return _datetime64(_gnssray._time_series(start, end, step))


def signal_models() -> dict:
    """Every signal model ``forecast(model=...)`` takes, name to one-line summary, in the order
    of the library's registry (docs/signal-models.md gives their parameters)."""
    return dict(_gnssray._signal_models())


def geodetic_to_ecef(lat_deg: float, lon_deg: float, height_m: float) -> np.ndarray:
    """ECEF (m) of a WGS84 latitude, longitude (degrees) and ellipsoidal height (m)."""
    return np.array(_gnssray._geodetic_to_ecef(float(lat_deg), float(lon_deg), float(height_m)))


class Map:
    """A voxel map (.gvx, from ``gnssray voxelize``): its grid frame, layers and channels, and the
    raycaster over them.

    The file is read into memory once (the library has no memory-mapped reader: .gvx sections
    are compressed and checksummed); channels are read-only numpy views of that memory.
    """

    def __init__(self, impl: "_gnssray._Map"):
        self._impl = impl

    @classmethod
    def load(cls, path: PathLike) -> "Map":
        """Reads a map. Raises InputError naming the file and what is wrong with it."""
        return cls(_gnssray._Map.load(os.fspath(path)))

    @property
    def path(self) -> str:
        return self._impl.path

    @property
    def frame(self) -> dict:
        """The grid: ``anchor_ecef`` (ECEF m of the corner of voxel (0, 0, 0)) and ``voxel_size_m``."""
        return {"anchor_ecef": np.array(self._impl.anchor_ecef), "voxel_size_m": self._impl.voxel_size_m}

    @property
    def layers(self) -> list:
        """Per layer: ``name``, ``role`` ("building" blocks, "foliage" attenuates), ``voxels`` (count)
        and ``channels`` (name -> {"values": read-only (voxels, components) array, "description"})."""
        return self._impl.layer_info()

    @property
    def layer_names(self) -> list:
        return [layer["name"] for layer in self._impl.layer_info()]

    def channels(self, layer: str) -> dict:
        """The channels of one layer: name -> read-only numpy array (voxels, components)."""
        for info in self._impl.layer_info():
            if info["name"] == layer:
                return {name: c["values"] for name, c in info["channels"].items()}
        raise KeyError(f"the map has no layer '{layer}' (layers: {', '.join(self.layer_names)})")

    @property
    def has_terrain(self) -> bool:
        return self._impl.has_terrain

    def cast(self, origins_ecef, directions, max_range_m=None, *, threads: int = 0, points: bool = True) -> dict:
        """Casts N rays through every layer.

        origins_ecef: (N, 3) ECEF (m); directions: (N, 3) ECEF, any non-zero length; max_range_m:
        (N,) segment lengths (m), default infinite (towards a satellite). threads=0 uses every core.
        Returns {layer name: {"voxels": uint32 (N,), "length_m": float64 (N,) path length through
        occupied voxels, "first_m": float64 (N,) distance to the first one (inf when none),
        "points": uint64 (N,) summed point counts}}: the numbers of ``gnssray rays``.
        """
        o, d, r = _rays(origins_ecef, directions, max_range_m)
        return self._impl.cast(o, d, r, int(threads), bool(points))

    def first_hit(self, origins_ecef, directions, max_range_m=None, *, layers: Optional[Sequence[str]] = None,
                  threads: int = 0) -> dict:
        """The first occupied voxel along each ray (stops there). Arguments as ``cast``; ``layers``
        restricts to the roles of these layers. Returns {"hit": uint8 (N,), "distance_m": float64
        (N,) (inf without a hit), "layer": int8 (N,) index into ``layers`` (-1 without a hit),
        "voxel": int32 (N, 3) grid index}."""
        o, d, r = _rays(origins_ecef, directions, max_range_m)
        return self._impl.first_hit(o, d, r, None if layers is None else list(layers), int(threads))

    def __repr__(self) -> str:
        names = ", ".join(f"{l['name']} ({l['voxels']} voxels)" for l in self.layers)
        return f"<gnssray.Map {self.path!r}: {self._impl.voxel_size_m} m voxels; {names}>"


class Orbits:
    """Satellite orbits, the CLI's ``--orbits``: files told by their content (SP3 precise orbits,
    RINEX navigation files, YUMA/SEM/Galileo XML almanacs, two-line elements; plain, gzip or .Z),
    merged with the most accurate class answering where it covers, or a nominal constellation
    ("nominal:GR", "nominal:GREC").

    near: the first time the orbits are for (datetime64 or ISO 8601, UTC): resolves an almanac's
    week rollover (YUMA and SEM write the week modulo 1024); default today."""

    def __init__(self, sources: Union[PathLike, Iterable[PathLike]], near=None):
        if isinstance(sources, (str, os.PathLike)):
            sources = [sources]
        self._sources = [os.fspath(s) for s in sources]
        near_ns = None if near is None else int(_gpst_ns("near", [near])[0])
        self._impl = _gnssray._Orbits.load(self._sources, near_ns)

    @property
    def sources(self) -> list:
        return list(self._sources)

    @property
    def description(self) -> str:
        return self._impl.description

    @property
    def approximate(self) -> bool:
        """True for nominal constellations (typical geometry, not the day's satellites), and for
        almanacs or TLEs whose coverage reaches past the age they are good for; ``accuracy()``
        says it for given times."""
        return self._impl.approximate

    def accuracy(self, start, end=None) -> dict:
        """Where the positions over [start, end] come from: ``label`` ("precise", "broadcast",
        "almanac 3.2 days old", "TLE 1.5 days old", "nominal", or several joined by " + "),
        ``approximate`` and its ``reason``, the ``description`` outputs print, and ``classes``: per
        class its name, min_age_days and max_age_days (NaN without an age) and good_for_days.
        start, end: datetime64 (UTC) or ISO 8601 strings; end defaults to start."""
        t = _gpst_ns("start", [start] if end is None else [start, end])
        return self._impl.accuracy(int(t[0]), int(t[-1]))

    @property
    def coverage(self) -> tuple:
        """First and last instant that may be asked (datetime64[ns], UTC)."""
        first, last = self._impl.coverage_gpst_ns
        t = _datetime64(np.array([first, last], dtype=np.int64))
        return t[0], t[1]

    def satellites(self, systems: str = "GRECJIS") -> list:
        """Satellite ids ("G05", ...) of these systems, sorted."""
        return self._impl.satellites(systems)

    def summary(self) -> str:
        """What was read, as ``gnssray orbits-info`` prints it."""
        return self._impl.summary()

    def positions(self, times, sats: Optional[Sequence[str]] = None) -> np.ndarray:
        """ECEF positions (m, Earth-fixed at each instant, no light time): float64 (T, S, 3), NaN
        where a satellite has no state. times: datetime64 (UTC) or ISO 8601 strings; sats: ids,
        default ``satellites()``. ProcessingError when a time is outside the coverage."""
        t = _gpst_ns("times", times)
        return self._impl.positions(t, list(self.satellites() if sats is None else sats))

    def __repr__(self) -> str:
        return f"<gnssray.Orbits {self.description}>"


def sky(orbits: Orbits, lla, times, mask_deg: float = 5.0, *, systems: str = "GRECJIS", light_time: bool = True):
    """Satellites in a receiver's sky: an ``xarray.Dataset`` with dims (time, sat) and variables
    azimuth_deg (clockwise from true north), elevation_deg, range_m and apparent_ecef (m, the
    position the signal comes from, with light time and Earth rotation), NaN below the mask.

    lla: (3,) latitude, longitude (degrees), ellipsoidal height (m); times: datetime64 (UTC) or
    ISO 8601 strings; mask_deg: elevation mask (degrees)."""
    import xarray as xr

    p = _float_array("lla", lla, "(3,) (lat_deg, lon_deg, height_m)", 1)
    if p.shape[0] != 3:
        raise ValueError(f"lla: expected a float64 array of shape (3,) (lat_deg, lon_deg, height_m), got {_describe(p)}")
    t = _gpst_ns("times", times)
    r = orbits._impl.sky(p[0], p[1], p[2], t, float(mask_deg), systems, bool(light_time))
    return xr.Dataset(
        {
            "azimuth_deg": (("time", "sat"), r["azimuth_deg"]),
            "elevation_deg": (("time", "sat"), r["elevation_deg"]),
            "range_m": (("time", "sat"), r["range_m"]),
            "apparent_ecef": (("time", "sat", "xyz"), r["apparent_ecef"]),
        },
        coords={"time": _datetime64(t), "sat": r["sat"], "xyz": ["x", "y", "z"]},
        attrs={"orbits": orbits.description, "approximate": int(orbits.approximate), "mask_deg": float(mask_deg),
               "receiver_lla": p.tolist()},
    )


def _plan(plan) -> Plan:
    if isinstance(plan, Plan):
        return plan
    if isinstance(plan, (str, os.PathLike)):
        return Plan.load(os.fspath(plan))
    a = _float_array("plan", plan, "(N, 2) (lat_deg, lon_deg)", 2, 2)
    return Plan._from_points(np.ascontiguousarray(a[:, 0]), np.ascontiguousarray(a[:, 1]), None, True)


def _altitudes(altitudes) -> list:
    a = _float_array("altitudes", altitudes, "(A,) (m)", 1)
    if a.size == 0:
        raise ValueError("altitudes: expected at least one altitude (m)")
    return a.tolist()


def forecast(map: Optional[Map], orbits: Orbits, plan, altitudes, times, *, model: str = "voxel-sum",
             systems: str = "GR", mask_deg: float = 5.0, altitude_mode: str = "agl", classes=(5, 8, 11),
             min_usable: int = 4, hdop_max: float = 10.0, weighted: bool = False, threads: int = 0,
             reference_ecef=None, exact: bool = False):
    """The forecast sweep (``gnssray forecast``): every (waypoint, altitude, time).

    map: a Map, or None for open sky; orbits: Orbits; plan: a Plan, a path (CSV, GeoJSON, KML) or
    an (N, 2) array of latitude, longitude (degrees); altitudes: metres in ``altitude_mode``
    ("agl" above the map's terrain, "ellipsoidal", "msl" above EGM96); times: datetime64 (UTC)
    or ISO 8601 strings; model: a signal model spec (docs/signal-models.md); systems: letters;
    mask_deg: elevation mask (degrees); classes: red, yellow, green maxima of the usable count.
    reference_ecef: the sky snapshot's reference receiver (ECEF m), default the centre of the
    receivers (set by gnssray.dask so that parts of a sweep equal the whole). exact: every
    receiver's own light time, look angles and DOP, as the command's ``--exact``; by default a
    grid shares each satellite's solve within the stated tolerance (docs/forecast.md).

    Returns an ``xarray.Dataset`` with dims (point, altitude, time): coords waypoint, lat_deg,
    lon_deg (point), alt_m (altitude), time (datetime64 UTC); variables height_m (point,
    altitude), n_above_mask, n_clear, n_attenuated, n_blocked, n_usable, gdop, pdop, hdop, vdop
    (NaN without a solution), class (0 red, 1 yellow, 2 green, 3 grey: CLASS_NAMES) and
    n_above_<letter> per system, as forecast.csv.
    """
    import xarray as xr

    p = _plan(plan)
    alts = _altitudes(altitudes)
    t = _gpst_ns("times", times)
    if len(classes) != 3:
        raise ValueError(f"classes: expected three increasing counts (red, yellow, green maxima), got {classes!r}")
    ref = None
    if reference_ecef is not None:
        r = _float_array("reference_ecef", reference_ecef, "(3,) (ECEF m)", 1)
        if r.shape[0] != 3:
            raise ValueError(f"reference_ecef: expected a float64 array of shape (3,) (ECEF m), got {_describe(r)}")
        ref = (float(r[0]), float(r[1]), float(r[2]))
    r = _gnssray._forecast(None if map is None else map._impl, orbits._impl, p, alts, t, model, systems,
                           float(mask_deg), altitude_mode, tuple(int(c) for c in classes), int(min_usable),
                           float(hdop_max), bool(weighted), int(threads), ref, bool(exact))
    dims = ("point", "altitude", "time")
    data = {"height_m": (("point", "altitude"), r.pop("height_m"))}
    attrs = {k: r.pop(k) for k in ("model", "orbits", "map")}
    attrs["approximate"] = int(r.pop("approximate"))
    attrs["altitude_mode"] = altitude_mode
    attrs["class_names"] = ",".join(CLASS_NAMES)
    for name, values in r.items():
        data[name] = (dims, values)
    coords = {
        "waypoint": ("point", p.names),
        "lat_deg": ("point", p.lat_deg),
        "lon_deg": ("point", p.lon_deg),
        "alt_m": ("altitude", np.asarray(alts)),
        "time": ("time", _datetime64(t)),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def reference_ecef(map: Optional[Map], plan, altitudes, altitude_mode: str = "agl") -> np.ndarray:
    """The centre (ECEF m) of a sweep's receivers: the sky snapshot's reference of ``forecast``."""
    return np.array(_gnssray._reference_ecef(None if map is None else map._impl, _plan(plan), _altitudes(altitudes),
                                             altitude_mode))
