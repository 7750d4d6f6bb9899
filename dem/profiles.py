"""Rough fracture traces: roughness (Z2, JRC), synthetic self-affine profiles, profile
files, and the gap and contact between the two faces of a fracture.

A *trace* (or profile) is a sampled curve ``y(x)``: ``x`` along the fracture (the shear
direction), ``y`` the height of the surface, both in m.  Pure numpy, no DEM needed.

Roughness
---------
``Z2`` is the root mean square of the slope of a trace sampled at a spacing ``dx``::

    Z2 = sqrt( 1/(m-1) * sum_{i=1}^{m-1} ((y_{i+1} - y_i) / dx)^2 )

(``m`` points).  It depends on ``dx`` (a rough trace is steeper at finer sampling), so
the correlations with Barton's joint roughness coefficient hold at ``dx = 0.5 mm``,
``Z2_SPACING``:

* ``JRC = 32.69 + 32.98 log10(Z2)``, used by "Experimental and Numerical Investigations
  of the Dynamic Permeability Evolution of a Fracture in Granite During Shearing Under
  Different Normal Stress Conditions" (Rock Mechanics and Rock Engineering), called
  ``form="paper3"`` here;
* ``JRC = 32.2 + 32.47 log10(Z2)``, Tse and Cruden (1979), fitted to Barton's ten
  standard profiles, ``form="tse-cruden"``.

Both are fits over Barton's scale JRC 0-20 (Z2 from about 0.1 to 0.4).  Below
``Z2 = 10**(-32.69/32.98) = 0.102`` (paper 3) the fit turns negative: such a trace is
smoother than Barton's smoothest profile and its JRC is reported as 0, the planar joint
(Z2 = 0).  So ``JRC = 0`` means planar, while any JRC > 0 means Z2 > 0.10.

Surfaces
--------
:func:`rough_surface` makes a self-affine surface ``y(x, z)`` (``z`` across the
fracture) by the same spectral synthesis, so that its slices along x are profiles of the
same Hurst exponent and, in expectation, the asked JRC: parallel traces of one fracture,
correlated across z as one surface's are (:class:`RoughSurface`, :func:`slice_positions`).

Faces of a fracture
-------------------
The lower face is a trace ``(x_l, y_l)``; the upper face ``(x_u, y_u)`` is moved by a
shear displacement ``u`` along +x and a normal offset ``v`` along +y (opening)::

    gap(x) = y_u(x - u) + v - y_l(x)

measured along y, normal to the mean plane (the mechanical aperture of the local cubic
law).  Where ``gap <= 0`` the faces touch (or would overlap: rigid faces cannot, so
those points count as contact with zero aperture).  Paper 3's *relative contact area*
is the length where the faces touch, projected on the shear direction with overlapping
contacts counted once, over the length of the fracture.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Z2_SPACING",
    "JRC_FORMS",
    "z2",
    "profile_z2",
    "jrc_from_z2",
    "z2_from_jrc",
    "rough_profile",
    "RoughSurface",
    "rough_surface",
    "slice_positions",
    "resample",
    "read_profile",
    "write_profile",
    "touching_offset",
    "FractureGap",
    "fracture_gap",
    "contact_fraction",
    "union_length",
]

#: Sampling interval at which Z2 is measured for the JRC correlations, m (0.5 mm).
Z2_SPACING = 0.5e-3

#: ``JRC = a + b log10(Z2)``: (a, b) of each correlation (see the module docstring).
JRC_FORMS = {
    "paper3": (32.69, 32.98),
    "tse-cruden": (32.2, 32.47),
}

#: Barton's scale of the joint roughness coefficient.
JRC_RANGE = (0.0, 20.0)


# --------------------------------------------------------------------- validation
def _positive(name: str, value, unit: str) -> float:
    value = float(value)
    if not (value > 0 and math.isfinite(value)):
        raise ValueError(f"{name} must be positive and finite ({unit}), got {value!r}")
    return value


def _check_jrc(jrc) -> float:
    jrc = float(jrc)
    lo, hi = JRC_RANGE
    if not (lo <= jrc <= hi):
        raise ValueError(f"jrc must be within Barton's scale {lo:g} to {hi:g}, got {jrc!r}")
    return jrc


def _form(form: str) -> tuple[float, float]:
    if form not in JRC_FORMS:
        raise ValueError(f"form must be one of {sorted(JRC_FORMS)}, got {form!r}")
    return JRC_FORMS[form]


def _trace(name: str, x, y) -> tuple[np.ndarray, np.ndarray]:
    """Validated ``(x, y)`` of a trace: 1D, same length, >= 2 points, finite, x increasing."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.ndim != 1 or y.shape != x.shape:
        raise ValueError(f"{name}: x and y must be 1D arrays of one length, got shapes {x.shape} and {y.shape}")
    if len(x) < 2:
        raise ValueError(f"{name}: a trace needs at least 2 points, got {len(x)}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError(f"{name}: x and y must be finite (no NaN or inf)")
    step = np.diff(x)
    if np.any(step <= 0):
        i = int(np.flatnonzero(step <= 0)[0])
        raise ValueError(f"{name}: x must increase strictly, but x[{i + 1}] = {x[i + 1]!r} m follows {x[i]!r} m")
    return x, y


# ---------------------------------------------------------------------- roughness
def z2(y, dx: float) -> float:
    """Root mean square slope ``Z2`` of heights ``y`` (m) sampled every ``dx`` (m).

    ``Z2 = sqrt(sum((y[i+1] - y[i]) / dx)^2 / (m - 1))``, dimensionless.  For the JRC
    correlations ``dx`` must be ``Z2_SPACING`` (0.5 mm); see :func:`profile_z2` for a
    trace sampled otherwise.
    """
    dx = _positive("dx", dx, "m")
    y = np.asarray(y, dtype=float)
    if y.ndim != 1 or len(y) < 2:
        raise ValueError(f"y must be a 1D array of at least 2 heights, got shape {y.shape}")
    if not np.all(np.isfinite(y)):
        raise ValueError("y must be finite (no NaN or inf)")
    slope = np.diff(y) / dx
    return float(np.sqrt(np.mean(slope**2)))


def resample(x, y, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """The trace ``(x, y)`` (m) sampled every ``dx`` (m) from ``x[0]``, by linear
    interpolation.

    The new samples are ``x[0] + i dx`` up to ``x[-1]`` (the last one is dropped if it
    would pass the end by more than 1e-9 dx).  Linear interpolation keeps every
    straight piece of the trace straight, so resampling a trace at a multiple of its
    own spacing returns its own points.
    """
    x, y = _trace("resample", x, y)
    dx = _positive("dx", dx, "m")
    span = x[-1] - x[0]
    if dx > span * (1 + 1e-12):
        raise ValueError(f"dx = {dx!r} m is longer than the trace ({span!r} m)")
    n = int(math.floor(span / dx + 1e-9)) + 1
    xs = x[0] + dx * np.arange(n)
    xs[-1] = min(xs[-1], x[-1])  # no extrapolation by rounding
    return xs, np.interp(xs, x, y)


def profile_z2(x, y, dx: float = Z2_SPACING) -> float:
    """Z2 of a trace ``(x, y)`` (m) measured at spacing ``dx`` (0.5 mm by default):
    the trace is resampled (:func:`resample`) and :func:`z2` taken."""
    xs, ys = resample(x, y, dx)
    return z2(ys, xs[1] - xs[0])


def jrc_from_z2(z2_value, form: str = "paper3"):
    """Joint roughness coefficient from Z2 at 0.5 mm: ``JRC = a + b log10(Z2)``.

    ``form="paper3"``: a = 32.69, b = 32.98; ``form="tse-cruden"``: a = 32.2, b = 32.47.
    Values below 0 (Z2 under about 0.10, smoother than Barton's smoothest profile) and
    ``Z2 = 0`` (planar) give 0.  Accepts a number or an array.
    """
    a, b = _form(form)
    value = np.asarray(z2_value, dtype=float)
    if np.any(~np.isfinite(value)) or np.any(value < 0):
        raise ValueError(f"z2 must be finite and >= 0, got {z2_value!r}")
    with np.errstate(divide="ignore"):
        jrc = np.maximum(a + b * np.log10(value), 0.0)
    return float(jrc) if jrc.ndim == 0 else jrc


def z2_from_jrc(jrc, form: str = "paper3") -> float:
    """Z2 at 0.5 mm that the correlation gives for ``jrc`` (0-20):
    ``Z2 = 10**((JRC - a) / b)``; ``jrc = 0`` is the planar joint, Z2 = 0."""
    a, b = _form(form)
    jrc = _check_jrc(jrc)
    return 0.0 if jrc == 0 else float(10.0 ** ((jrc - a) / b))


# ------------------------------------------------------------- synthetic profiles
def _self_affine_heights(n: int, hurst: float, rng: np.random.Generator) -> np.ndarray:
    """``n`` heights of a self-affine trace by spectral synthesis (arbitrary scale).

    Fourier amplitudes ``|Y(k)| ~ k^-(1/2 + H)``, so that the power spectrum falls as
    ``k^-(1+2H)`` (a 1D profile of Hurst exponent H: heights over a distance r differ
    by ~ r^H), with Gaussian real and imaginary parts (random phases).  The series is
    made twice as long as needed and cut, so the trace is not forced to be periodic;
    its mean and least-squares slope are removed, so that y = 0 is its mean plane.
    """
    size = 2 * n
    k = np.fft.rfftfreq(size)
    amplitude = np.zeros_like(k)
    amplitude[1:] = k[1:] ** -(0.5 + hurst)  # k = 0 (the mean) stays 0
    spectrum = amplitude * (rng.standard_normal(len(k)) + 1j * rng.standard_normal(len(k)))
    y = np.fft.irfft(spectrum, size)[:n]
    t = np.arange(n, dtype=float)
    slope, intercept = np.polyfit(t, y, 1)
    return y - (slope * t + intercept)


def _check_synthesis(length, jrc, hurst, dx, what: str) -> tuple[float, float, float, float]:
    """The checks :func:`rough_profile` and :func:`rough_surface` share: ``length`` and
    ``dx`` (m) positive, ``dx`` no longer than the ``what`` ("trace" or "surface"),
    ``jrc`` 0-20, ``0 < hurst < 1``; returns them as floats."""
    length = _positive("length", length, "m")
    jrc = _check_jrc(jrc)
    hurst = float(hurst)
    if not (0.0 < hurst < 1.0):
        raise ValueError(f"hurst must be between 0 and 1 (exclusive), got {hurst!r}")
    dx = _positive("dx", dx, "m")
    if dx > length:
        raise ValueError(f"dx = {dx!r} m is longer than the {what} (length {length!r} m)")
    return length, jrc, hurst, dx


def rough_profile(
    length: float,
    jrc: float,
    hurst: float = 0.8,
    dx: float = Z2_SPACING,
    seed: int | np.random.Generator = 0,
    form: str = "paper3",
) -> tuple[np.ndarray, np.ndarray]:
    """A synthetic self-affine fracture trace of a given JRC.

    Parameters
    ----------
    length : float
        Length of the trace along x, m (70 mm for paper 3's specimen).
    jrc : float
        Joint roughness coefficient, 0 to 20.  0 gives a planar trace (y = 0).
    hurst : float
        Hurst exponent H, 0 < H < 1 (rock fractures: about 0.5 to 0.9).  Power spectrum
        ``~ k^-(1+2H)``; the smaller H, the more the roughness sits at short wavelengths.
    dx : float
        Sampling interval of the returned trace, m (0.5 mm by default).  The trace's
        points are ``linspace(0, length, round(length / dx) + 1)``, so the spacing is
        ``dx`` adjusted to fit the length a whole number of times.
    seed : int or numpy.random.Generator
        Same seed, same trace.
    form : {"paper3", "tse-cruden"}
        The JRC-Z2 correlation (see :func:`jrc_from_z2`).

    Returns
    -------
    x, y : arrays, m
        ``x`` from 0 to ``length``; ``y`` heights about the mean plane y = 0.  The
        heights are scaled so that Z2 of the trace sampled at 0.5 mm
        (:func:`profile_z2`, linear interpolation) is exactly ``z2_from_jrc(jrc)``,
        whatever ``dx``: its JRC is the one asked for.
    """
    length, jrc, hurst, dx = _check_synthesis(length, jrc, hurst, dx, "trace")
    target = z2_from_jrc(jrc, form)  # validates form
    n = max(int(round(length / dx)), 1) + 1
    x = np.linspace(0.0, length, n)
    if jrc == 0:
        return x, np.zeros(n)
    if length < 2 * Z2_SPACING:
        raise ValueError(
            f"length = {length!r} m is shorter than two steps of 0.5 mm, the spacing at which Z2 "
            "(and so the JRC) is measured"
        )
    if n < 3:
        raise ValueError(f"dx = {dx!r} m leaves only 2 points on the trace; a rough trace needs at least 3")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    y = _self_affine_heights(n, hurst, rng)
    # Z2 of a linear interpolant is linear in the heights: one scaling hits the target.
    return x, y * (target / profile_z2(x, y))


# ------------------------------------------------------------- synthetic surfaces
def _self_affine_surface(nx: int, nz: int, dx: float, dz: float, hurst: float,
                         rng: np.random.Generator) -> np.ndarray:
    """``(nz, nx)`` heights of a self-affine surface by spectral synthesis (arbitrary scale).

    The 2D analogue of :func:`_self_affine_heights`: Fourier amplitudes ``|Z(k)| ~
    |k|^-(1 + H)`` of the wavevector ``k = (k_x, k_z)`` (isotropic), so that the 2D power
    spectrum falls as ``|k|^-(2+2H)`` and every straight line through the surface, a
    slice along x say, has the 1D power spectrum ``k_x^-(1+2H)`` of a profile of Hurst
    exponent H: the convention of :func:`rough_profile`.  Generated on a grid twice as
    long and twice as wide and cut (not periodic); the least-squares plane is removed.
    """
    kx = np.fft.rfftfreq(2 * nx, dx)  # cycles per m
    kz = np.fft.fftfreq(2 * nz, dz)
    k = np.hypot(kz[:, None], kx[None, :])
    amplitude = np.zeros_like(k)
    amplitude[k > 0] = k[k > 0] ** -(1.0 + hurst)  # k = 0 (the mean) stays 0
    noise = rng.standard_normal(k.shape) + 1j * rng.standard_normal(k.shape)
    h = np.fft.irfft2(amplitude * noise, s=(2 * nz, 2 * nx))[:nz, :nx]
    zz, xx = np.meshgrid(np.arange(nz, dtype=float), np.arange(nx, dtype=float), indexing="ij")
    design = np.column_stack([np.ones(h.size), xx.ravel(), zz.ravel()])
    plane, *_ = np.linalg.lstsq(design, h.ravel(), rcond=None)
    return h - (design @ plane).reshape(h.shape)


def _slice_z2(x: np.ndarray, heights: np.ndarray) -> np.ndarray:
    """Z2 at 0.5 mm (:func:`profile_z2`) of every row of ``heights`` (m), each row's
    least-squares line taken out first (as a specimen takes a measured profile: a tilted
    trace is not rough)."""
    out = np.empty(len(heights))
    for i, row in enumerate(heights):
        out[i] = profile_z2(x, row - np.polyval(np.polyfit(x, row, 1), x))
    return out


@dataclass(frozen=True, eq=False)
class RoughSurface:
    """A rough fracture surface ``y = height[j, i]`` at ``(x[i], z[j])`` (m).

    ``x`` runs along the fracture (the shear direction), ``z`` across it (the core's
    width); ``y`` is the height about the mean plane.  ``z2`` is the Z2 (at 0.5 mm) that
    a slice along x has in expectation (:func:`rough_surface`), ``jrc`` its JRC, ``hurst``
    the Hurst exponent.
    """

    x: np.ndarray
    z: np.ndarray
    height: np.ndarray
    hurst: float
    z2: float
    jrc: float

    @property
    def width(self) -> float:
        """Extent across the fracture, m."""
        return float(self.z[-1] - self.z[0])

    def row(self, z: float) -> int:
        """Index of the grid row nearest to ``z`` (m, within the width): the row a slice
        at ``z`` takes (its actual position is ``self.z[row]``, within half a row
        spacing of ``z``)."""
        z = float(z)
        if not (self.z[0] <= z <= self.z[-1]):
            raise ValueError(f"z = {z!r} m lies outside the surface's width [{self.z[0]!r}, {self.z[-1]!r}] m")
        return int(np.argmin(np.abs(self.z - z)))

    def slice(self, z: float) -> tuple[np.ndarray, np.ndarray]:
        """The trace ``(x, y)`` (m) along x at ``z`` (m): the grid row nearest to ``z``
        (:meth:`row`; interpolating between rows would average two profiles and smooth
        them)."""
        row = self.row(z)
        return self.x.copy(), self.height[row].copy()

    def slices(self, n: int) -> tuple[np.ndarray, list]:
        """``n`` slices along x, one for each of ``n`` equal strips across the width, at
        the grid row nearest the strip's centre ``z_0 + (j + 1/2) W / n``: the rows'
        actual positions (m; within half a row spacing of the centres) and traces.
        ``n`` must leave each slice its own row."""
        centres = slice_positions(self.width, n) + self.z[0]
        if int(n) > len(self.z):
            raise ValueError(f"n = {n!r} slices is more than the surface's {len(self.z)} grid rows")
        rows = [self.row(z) for z in centres]
        if len(set(rows)) < len(rows):
            raise ValueError(f"n = {n!r} slices: two strips' centres fall on one grid row (row spacing "
                             f"{float(self.z[1] - self.z[0]):g} m); give fewer slices or a finer dz")
        return self.z[rows].copy(), [(self.x.copy(), self.height[row].copy()) for row in rows]

    def slice_z2(self) -> np.ndarray:
        """Z2 at 0.5 mm of every grid row (each row's linear trend taken out)."""
        return _slice_z2(self.x, self.height)


def slice_positions(width: float, n: int) -> np.ndarray:
    """Positions (m) of ``n`` slices across a fracture ``width`` m wide: the centres of
    ``n`` equal strips, ``(j + 1/2) width / n``, each slice standing for its strip."""
    width = _positive("width", width, "m")
    if isinstance(n, (bool, np.bool_)) or int(n) != n or n < 1:
        raise ValueError(f"n must be a whole number of slices, at least 1, got {n!r}")
    return (np.arange(int(n)) + 0.5) * (width / int(n))


def rough_surface(
    length: float,
    width: float,
    jrc: float,
    hurst: float = 0.8,
    dx: float = Z2_SPACING,
    dz: float | None = None,
    seed: int | np.random.Generator = 0,
    form: str = "paper3",
) -> RoughSurface:
    """A synthetic self-affine fracture surface whose slices along x have a given JRC.

    Parameters
    ----------
    length : float
        Extent along x (the shear direction), m (paper 3: 70 mm).
    width : float
        Extent across, along z, m (paper 3's cores: 38 mm).
    jrc : float
        JRC (0-20) of a slice along x, in expectation; 0 gives a planar surface.
    hurst : float
        Hurst exponent H, 0 < H < 1, as in :func:`rough_profile`: a slice's power
        spectrum falls as ``k^-(1+2H)`` (the surface's 2D one as ``|k|^-(2+2H)``).
    dx, dz : float
        Grid spacings along x and z, m (0.5 mm; ``dz`` defaults to ``dx``), each
        adjusted to fit its extent a whole number of times.
    seed : int or numpy.random.Generator
        Same seed, same surface.
    form : {"paper3", "tse-cruden"}
        The JRC-Z2 correlation (:func:`jrc_from_z2`).

    Returns
    -------
    RoughSurface
        Heights (m) on the grid.  Scaled so that the root mean square of the rows' Z2
        (at 0.5 mm, each row's line taken out) is ``z2_from_jrc(jrc)``: one slice's Z2
        scatters about it (a single trace of :func:`rough_profile` is scaled to it
        exactly; a surface has one scale for all its slices), its mean over the slices a
        percent or so below (the mean of a root).  The roughness across z is
        statistically the same as along x (isotropic).
    """
    length, jrc, hurst, dx = _check_synthesis(length, jrc, hurst, dx, "surface")
    width = _positive("width", width, "m")
    dz = dx if dz is None else _positive("dz", dz, "m")
    if dz > width:
        raise ValueError(f"dz = {dz!r} m is wider than the surface (width {width!r} m)")
    target = z2_from_jrc(jrc, form)
    nx = max(int(round(length / dx)), 1) + 1
    nz = max(int(round(width / dz)), 1) + 1
    x = np.linspace(0.0, length, nx)
    z = np.linspace(0.0, width, nz)
    if jrc == 0:
        return RoughSurface(x, z, np.zeros((nz, nx)), hurst, 0.0, 0.0)
    if length < 2 * Z2_SPACING:
        raise ValueError(f"length = {length!r} m is shorter than two steps of 0.5 mm, the spacing at which Z2 "
                         "(and so the JRC) is measured")
    if nx < 3:
        raise ValueError(f"dx = {dx!r} m leaves only 2 points along x; a rough surface needs at least 3")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    h = _self_affine_surface(nx, nz, x[1] - x[0], z[1] - z[0] if nz > 1 else dz, hurst, rng)
    # Z2 of a linear interpolant is linear in the heights: one scale for the whole surface.
    scale = target / np.sqrt(np.mean(_slice_z2(x, h) ** 2))
    return RoughSurface(x, z, h * scale, hurst, target, jrc)


# --------------------------------------------------------------------- profile files
def read_profile(path, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Read a measured trace from a two-column text file ``x y``.

    One point per line, x and y in m (or multiplied by ``scale``: 1e-3 for a file in
    mm), separated by spaces, tabs or a comma; ``#`` starts a comment, blank lines are
    skipped.  ``x`` must increase strictly.

    Raises
    ------
    ValueError
        Naming the file, the line and the problem: a line without exactly two columns,
        text that is not a number, NaN or inf, x not increasing, fewer than 2 points.
    """
    scale = _positive("scale", scale, "m per file unit")
    name = os.fspath(path)
    rows, lines = [], []
    with open(path, encoding="utf-8-sig") as handle:  # -sig: a byte-order mark is skipped
        for number, raw in enumerate(handle, start=1):
            text = raw.split("#", 1)[0].replace(",", " ").split()
            if not text:
                continue
            if len(text) != 2:
                raise ValueError(
                    f"{name} line {number}: expected 2 columns (x y), found {len(text)}: {raw.strip()!r}"
                )
            try:
                point = [float(v) for v in text]
            except ValueError:
                raise ValueError(f"{name} line {number}: not a number in {raw.strip()!r}") from None
            if not all(math.isfinite(v) for v in point):
                raise ValueError(f"{name} line {number}: NaN or inf in {raw.strip()!r}")
            if rows and point[0] <= rows[-1][0]:
                raise ValueError(
                    f"{name} line {number}: x = {point[0]!r} does not increase (previous point, line "
                    f"{lines[-1]}, has x = {rows[-1][0]!r}); x must increase strictly along the trace"
                )
            rows.append(point)
            lines.append(number)
    if len(rows) < 2:
        raise ValueError(f"{name} holds {len(rows)} point{'s' * (len(rows) != 1)}; a profile needs at least 2")
    data = np.array(rows) * scale
    return data[:, 0].copy(), data[:, 1].copy()


def write_profile(path, x, y) -> None:
    """Write a trace (m) as the two-column file :func:`read_profile` reads."""
    x, y = _trace("write_profile", x, y)
    np.savetxt(path, np.column_stack([x, y]), header="x (m)  y (m)", fmt="%.9e")


# ------------------------------------------------------------ the two faces together
def _face_on_grid(lower, upper, shear_displacement: float):
    """Both faces on the union of their sample points where they overlap.

    Returns ``(x, y_lower, y_upper)``: the upper face's points moved by the shear
    displacement and the lower face's points, merged, inside the x range both cover.
    Both faces are piecewise linear between their points, so the gap is linear
    between consecutive points of this grid: no contact can hide between them.
    """
    xl, yl = _trace("lower", *lower)
    xu, yu = _trace("upper", *upper)
    u = float(shear_displacement)
    if not math.isfinite(u):
        raise ValueError(f"shear_displacement must be finite (m), got {shear_displacement!r}")
    xu = xu + u
    start, end = max(xl[0], xu[0]), min(xl[-1], xu[-1])
    if not end > start:
        raise ValueError(
            f"the faces do not overlap along x after a shear displacement of {u!r} m "
            f"(lower {xl[0]!r} to {xl[-1]!r} m, upper {xu[0]!r} to {xu[-1]!r} m)"
        )
    x = np.union1d(xl, xu)
    x = np.unique(np.concatenate([[start, end], x[(x > start) & (x < end)]]))
    # A point of one face that falls within rounding of a point of the other (a shear
    # displacement that is a whole number of samples) would leave a segment of ~1e-19 m:
    # such near-duplicates are merged, keeping the first.
    tol = 1e-6 * min(np.diff(xl).min(), np.diff(xu).min())
    keep = np.r_[True, np.diff(x) > tol]
    x = x[keep]
    if x[-1] != end:  # the end itself was merged into a point just before it
        x[-1] = end
    return x, np.interp(x, xl, yl), np.interp(x, xu, yu)


def touching_offset(lower, upper, shear_displacement: float = 0.0) -> float:
    """Normal offset ``v`` (m) at which the sheared upper face just touches the lower
    one: the smallest ``v`` with ``gap >= 0`` everywhere (one point of contact).

    ``lower`` and ``upper`` are ``(x, y)`` traces in m.  For mated faces (the same
    trace) at zero shear it is 0; a rough fracture sheared by ``u`` rides up on its
    asperities by ``touching_offset(lower, upper, u)``: the dilation of rigid faces.
    """
    x, y_lower, y_upper = _face_on_grid(lower, upper, shear_displacement)
    return float(np.max(y_lower - y_upper))


@dataclass(frozen=True)
class FractureGap:
    """The gap between the two faces of a fracture along the shear direction.

    Attributes
    ----------
    x : (k,) array
        Positions along the shear direction, m: the sample points of both faces
        where they overlap.
    aperture : (k,) array
        ``max(gap, 0)`` at ``x``, m; linear in between (as the faces are).
    contact_length : float
        Length of x over which the faces touch (``gap <= 0``), m, each place counted
        once.
    length : float
        Length of the overlap of the two faces along x, m.
    """

    x: np.ndarray
    aperture: np.ndarray
    contact_length: float
    length: float

    @property
    def contact_fraction(self) -> float:
        """Relative contact area: ``contact_length / length`` (0 to 1)."""
        return self.contact_length / self.length

    @property
    def mean_aperture(self) -> float:
        """Mean aperture over the overlap, m (the trapezoidal rule, exact for the
        piecewise linear gap wherever the faces are apart)."""
        area = 0.5 * (self.aperture[1:] + self.aperture[:-1]) * np.diff(self.x)
        return float(area.sum() / self.length)

    def __str__(self) -> str:
        return (
            f"FractureGap over {self.length * 1e3:.3f} mm\n"
            f"  mean aperture     {self.mean_aperture * 1e6:.3f} um (max {self.aperture.max() * 1e6:.3f} um)\n"
            f"  contact length    {self.contact_length * 1e3:.3f} mm\n"
            f"  contact fraction  {100 * self.contact_fraction:.2f} %"
        )


def union_length(start, end) -> float:
    """Total length (m) covered by the intervals ``[start_i, end_i]`` on a line, each
    place counted once however many intervals cover it.

    This is paper 3's projection of contacts on the shear direction with overlaps
    counted once: for DEM contacts, ``start`` and ``end`` are the ends of each active
    contact's section projected on the shear direction.
    """
    start = np.asarray(start, dtype=float).ravel()
    end = np.asarray(end, dtype=float).ravel()
    if start.shape != end.shape:
        raise ValueError(f"start and end must have one value per interval, got {start.shape} and {end.shape}")
    if not (np.all(np.isfinite(start)) and np.all(np.isfinite(end))):
        raise ValueError("interval ends must be finite")
    if np.any(end < start):
        i = int(np.flatnonzero(end < start)[0])
        raise ValueError(f"interval {i} ends at {end[i]!r} m before it starts ({start[i]!r} m)")
    if start.size == 0:
        return 0.0
    order = np.argsort(start, kind="stable")
    start, end = start[order], end[order]
    # The furthest end reached so far: an interval starting before it overlaps.
    reach = np.maximum.accumulate(end)
    covered_before = np.r_[start[0], reach[:-1]]
    new = np.maximum(end - np.maximum(start, covered_before), 0.0)
    new[0] = end[0] - start[0]
    return float(new.sum())


def _contact_intervals(x: np.ndarray, gap: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Intervals of x where the linear interpolant of ``gap`` is <= 0."""
    g0, g1 = gap[:-1], gap[1:]
    x0, x1 = x[:-1], x[1:]
    closed0, closed1 = g0 <= 0, g1 <= 0
    # Where the gap changes sign within a segment, its zero by linear interpolation.
    with np.errstate(divide="ignore", invalid="ignore"):
        crossing = x0 + (x1 - x0) * g0 / (g0 - g1)
    start = np.where(closed0, x0, crossing)
    end = np.where(closed1, x1, crossing)
    touching = closed0 | closed1
    return start[touching], end[touching]


def fracture_gap(lower, upper, shear_displacement: float = 0.0, normal_offset: float = 0.0) -> FractureGap:
    """Aperture along the fracture and the faces' contact, for the upper face moved by
    ``shear_displacement`` (m, along +x) and ``normal_offset`` (m, along +y, opening).

    ``lower`` and ``upper`` are ``(x, y)`` traces in m (see the module docstring for the
    gap); the faces are taken linear between their points, and the contact found
    exactly for such faces.  Places where the faces would overlap count as contact
    with zero aperture, and so do gaps within 1e-9 of the faces' height range (the
    rounding left where a face rests on the other).
    """
    v = float(normal_offset)
    if not math.isfinite(v):
        raise ValueError(f"normal_offset must be finite (m), got {normal_offset!r}")
    x, y_lower, y_upper = _face_on_grid(lower, upper, shear_displacement)
    gap = y_upper + v - y_lower
    # Faces resting on each other (v from touching_offset) leave gaps of +-1e-19 m from
    # rounding where they touch: gaps within 1e-9 of the faces' height range are closed.
    tolerance = 1e-9 * max(np.ptp(y_lower), np.ptp(y_upper))
    gap = np.where(gap <= tolerance, np.minimum(gap, 0.0), gap)
    start, end = _contact_intervals(x, gap)
    return FractureGap(
        x=x,
        aperture=np.maximum(gap, 0.0),
        contact_length=union_length(start, end),
        length=float(x[-1] - x[0]),
    )


def contact_fraction(lower, upper, shear_displacement: float = 0.0, normal_offset: float = 0.0) -> float:
    """Paper 3's relative contact area of two faces: the fraction of the fracture's
    length (0 to 1) where they touch, projected on the shear direction, each place
    counted once.  Arguments as :func:`fracture_gap`."""
    return fracture_gap(lower, upper, shear_displacement, normal_offset).contact_fraction
