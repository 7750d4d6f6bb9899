"""Rough fracture traces: Z2 and JRC, synthetic self-affine profiles, profile files, and
the gap and contact of two faces, against hand values and exact geometry."""

import math

import numpy as np
import pytest

from dem.profiles import (JRC_FORMS, Z2_SPACING, contact_fraction, fracture_gap, jrc_from_z2, profile_z2,
                          read_profile, resample, rough_profile, rough_surface, slice_positions, touching_offset, union_length, write_profile,
                          z2, z2_from_jrc)


# ------------------------------------------------------------------------- Z2 and JRC
def test_z2_of_a_zigzag_and_of_a_line():
    # Slopes +2, -2, +2: the root mean square slope is 2.
    assert z2([0.0, 1e-3, 0.0, 1e-3], 0.5e-3) == pytest.approx(2.0, rel=1e-14)
    x = np.arange(0, 0.07, 0.5e-3)
    assert z2(0.1 * x, 0.5e-3) == pytest.approx(0.1, rel=1e-12)


def test_z2_of_a_sine_sampled_over_whole_periods():
    # y = A sin(2 pi x / w) sampled at dx: each difference is 2 A sin(pi dx / w) cos(...),
    # whose mean square over whole periods is half its peak: Z2 = sqrt(2) A sin(pi dx/w) / dx.
    amplitude, wavelength, dx = 0.4e-3, 10e-3, 0.5e-3
    x = np.arange(0, 70e-3 + dx / 2, dx)  # 7 whole periods
    expected = math.sqrt(2) * amplitude * math.sin(math.pi * dx / wavelength) / dx
    assert z2(amplitude * np.sin(2 * np.pi * x / wavelength), dx) == pytest.approx(expected, rel=1e-12)


# Paper 3's six samples (Z2 at 0.5 mm -> JRC as printed).  The fifth row, Z2 0.265 ->
# JRC 13.17, does not follow the paper's own formula (0.265 gives 13.67; 13.17 needs
# Z2 = 0.256), so it is left out; the others agree to the rounding of Z2 to three
# digits (d JRC = 32.98 / ln 10 * dZ2 / Z2 <= 0.03).
PAPER3_SAMPLES = [(0.283, 14.62), (0.264, 13.60), (0.259, 13.35), (0.245, 12.54), (0.251, 12.89)]


@pytest.mark.parametrize("z2_value, jrc", PAPER3_SAMPLES)
def test_paper3_jrc_of_its_samples(z2_value, jrc):
    assert jrc_from_z2(z2_value) == pytest.approx(jrc, abs=0.03)


def test_tse_cruden_by_hand():
    # 32.2 + 32.47 log10(0.2) = 32.2 - 32.47 * 0.698970 = 32.2 - 22.6956 = 9.5044
    assert jrc_from_z2(0.2, form="tse-cruden") == pytest.approx(9.5044, abs=1e-4)
    assert jrc_from_z2(1.0, form="tse-cruden") == pytest.approx(32.2)


@pytest.mark.parametrize("form", sorted(JRC_FORMS))
def test_inverse_and_the_planar_end(form):
    jrc = np.linspace(0.5, 20, 40)
    back = jrc_from_z2(np.array([z2_from_jrc(j, form) for j in jrc]), form)
    np.testing.assert_allclose(back, jrc, rtol=1e-12)
    assert z2_from_jrc(0.0, form) == 0.0 and jrc_from_z2(0.0, form) == 0.0
    # Smoother than Barton's smoothest profile: the fit would be negative, JRC is 0.
    assert jrc_from_z2(0.05, form) == 0.0


def test_profile_z2_resamples_to_half_a_millimetre():
    x = np.linspace(0, 0.07, 1401)  # 0.05 mm
    y = 1e-3 * np.sin(2 * np.pi * x / 7e-3)
    assert profile_z2(x, y) == pytest.approx(z2(y[::10], 0.5e-3), rel=1e-12)


# ------------------------------------------------------------------ synthetic profiles
@pytest.mark.parametrize("hurst", [0.5, 0.7, 0.9])
@pytest.mark.parametrize("dx", [0.5e-3, 0.1e-3])
def test_rough_profile_has_the_requested_jrc(hurst, dx):
    for jrc in (2.0, 5.0, 10.0, 14.62, 20.0):
        for seed in range(3):
            x, y = rough_profile(0.07, jrc, hurst=hurst, dx=dx, seed=seed)
            assert x[0] == 0.0 and x[-1] == pytest.approx(0.07, rel=1e-12)
            assert jrc_from_z2(profile_z2(x, y)) == pytest.approx(jrc, rel=0.05)
            # The trace lies about its mean plane y = 0.
            assert abs(y.mean()) < 1e-9 * np.ptp(y) * len(y)
            assert abs(np.polyfit(x, y, 1)[0]) < 1e-9


def test_rough_profile_at_half_a_millimetre_uses_z2_directly():
    x, y = rough_profile(0.07, 12.54, seed=3)
    assert len(x) == 141
    assert jrc_from_z2(z2(y, Z2_SPACING)) == pytest.approx(12.54, rel=1e-9)
    assert jrc_from_z2(z2(y, Z2_SPACING), form="tse-cruden") != pytest.approx(12.54, rel=1e-3)
    x, y = rough_profile(0.07, 12.54, seed=3, form="tse-cruden")
    assert jrc_from_z2(z2(y, Z2_SPACING), form="tse-cruden") == pytest.approx(12.54, rel=1e-9)


def test_rough_profile_is_reproducible_and_planar_at_jrc_0():
    a = rough_profile(0.07, 10, seed=4)
    np.testing.assert_array_equal(a[1], rough_profile(0.07, 10, seed=4)[1])
    np.testing.assert_array_equal(a[1], rough_profile(0.07, 10, seed=np.random.default_rng(4))[1])
    assert not np.allclose(a[1], rough_profile(0.07, 10, seed=5)[1])
    x, y = rough_profile(0.07, 0.0)
    assert np.all(y == 0.0) and profile_z2(x, y) == 0.0 and jrc_from_z2(profile_z2(x, y)) == 0.0


@pytest.mark.parametrize("hurst", [0.5, 0.7, 0.9])
def test_rough_profile_is_self_affine(hurst):
    # Heights a lag r apart differ by ~ r^H: the slope of log <dy^2> against log r is
    # 2H.  Averaged over 20 traces, the fit over lags of 1 to 16 samples recovers H to
    # within 0.08 (the removed mean plane bends the longest lags).
    estimates = []
    for seed in range(20):
        _, y = rough_profile(0.07, 10, hurst=hurst, dx=0.05e-3, seed=seed)
        lags = np.array([1, 2, 4, 8, 16])
        msd = [np.mean((y[lag:] - y[:-lag]) ** 2) for lag in lags]
        estimates.append(np.polyfit(np.log(lags), np.log(msd), 1)[0] / 2)
    assert np.mean(estimates) == pytest.approx(hurst, abs=0.08)


def test_resample_returns_the_points_at_a_multiple_of_the_spacing():
    x = np.linspace(0, 0.01, 101)
    y = np.sin(x * 500)
    xs, ys = resample(x, y, 0.5e-3)
    np.testing.assert_allclose(xs, x[::5], rtol=0, atol=1e-15)
    np.testing.assert_allclose(ys, y[::5], rtol=0, atol=1e-15)
    # A straight trace stays straight at any spacing.
    xs, ys = resample(x, 3 * x - 1, 0.37e-3)
    np.testing.assert_allclose(ys, 3 * xs - 1, atol=1e-14)
    assert xs[-1] <= x[-1]


@pytest.mark.parametrize("kwargs, name", [
    (dict(jrc=-1), "jrc"), (dict(jrc=20.5), "jrc"), (dict(jrc=float("nan")), "jrc"),
    (dict(hurst=0.0), "hurst"), (dict(hurst=1.0), "hurst"), (dict(hurst=1.3), "hurst"),
    (dict(length=0.0), "length"), (dict(length=-0.07), "length"),
    (dict(dx=0.0), "dx"), (dict(dx=-1e-3), "dx"), (dict(dx=1.0), "dx"),
    (dict(form="barton"), "form"), (dict(length=0.8e-3, dx=0.1e-3), "length"),
    (dict(length=2e-3, dx=1.5e-3), "only 2 points"),
])
def test_rough_profile_rejects_bad_input(kwargs, name):
    args = dict(length=0.07, jrc=10.0) | kwargs
    with pytest.raises(ValueError, match=name):
        rough_profile(**args)


def test_z2_and_jrc_reject_bad_input():
    with pytest.raises(ValueError, match="dx"):
        z2([0.0, 1.0], 0.0)
    with pytest.raises(ValueError, match="at least 2"):
        z2([0.0], 0.5e-3)
    with pytest.raises(ValueError, match="finite"):
        z2([0.0, np.nan], 0.5e-3)
    with pytest.raises(ValueError, match="z2"):
        jrc_from_z2(-0.1)
    with pytest.raises(ValueError, match="jrc"):
        z2_from_jrc(21)
    with pytest.raises(ValueError, match="form"):
        jrc_from_z2(0.2, form="paper4")


# ---------------------------------------------------------------------- profile files
def test_read_profile_round_trip_comments_commas_and_scale(tmp_path):
    x, y = rough_profile(0.01, 8, seed=1)
    path = tmp_path / "trace.txt"
    write_profile(path, x, y)
    xr, yr = read_profile(path)
    np.testing.assert_allclose(xr, x, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(yr, y, rtol=1e-9, atol=1e-15)
    mm = tmp_path / "scan_mm.csv"
    mm.write_text("# laser scan, mm\n\n0.0, 0.10\n0.5, 0.25   # a peak\n1.0,0.05\n")
    xr, yr = read_profile(mm, scale=1e-3)
    np.testing.assert_allclose(xr, [0.0, 0.5e-3, 1.0e-3])
    np.testing.assert_allclose(yr, [0.1e-3, 0.25e-3, 0.05e-3])


@pytest.mark.parametrize("text, message", [
    ("0.0 0.0\n", "holds 1 point; a profile needs at least 2"),
    ("# only a comment\n", "holds 0 points"),
    ("0.0 0.0\n1e-3 0.0 5.0\n", "line 2: expected 2 columns (x y), found 3"),
    ("0.0\n1e-3 0.0\n", "line 1: expected 2 columns (x y), found 1"),
    ("0.0 0.0\n1e-3 nan\n", "line 2: NaN or inf"),
    ("0.0 0.0\n1e-3 abc\n", "line 2: not a number"),
    ("0.0 0.0\n2e-3 0.0\n1e-3 0.0\n", "line 3: x = 0.001 does not increase"),
    ("0.0 0.0\n0.0 1e-4\n", "line 2: x = 0.0 does not increase"),
])
def test_read_profile_names_the_problem(tmp_path, text, message):
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(ValueError) as error:
        read_profile(path)
    assert message in str(error.value) and "bad.txt" in str(error.value)


# ------------------------------------------------------------ two faces: gap, contact
def test_mated_faces_touch_everywhere_and_open_evenly():
    x, y = rough_profile(0.07, 13, seed=2)
    closed = fracture_gap((x, y), (x, y))
    assert closed.contact_fraction == 1.0 and np.all(closed.aperture == 0.0)
    opened = fracture_gap((x, y), (x, y), normal_offset=20e-6)
    assert opened.contact_fraction == 0.0
    np.testing.assert_allclose(opened.aperture, 20e-6, rtol=1e-9)
    assert opened.mean_aperture == pytest.approx(20e-6, rel=1e-9)


def test_contact_of_a_v_on_a_plane_is_found_between_the_samples():
    # Upper face |x - 0.5| - 0.25 on a flat lower face, three points only: the faces
    # overlap on [0.25, 0.75], found exactly by linear interpolation of the gap.
    lower = ([0.0, 1.0], [0.0, 0.0])
    upper = ([0.0, 0.5, 1.0], [0.25, -0.25, 0.25])
    gap = fracture_gap(lower, upper)
    assert gap.contact_length == pytest.approx(0.5, rel=1e-14)
    assert gap.contact_fraction == pytest.approx(0.5, rel=1e-14)
    np.testing.assert_allclose(gap.aperture, [0.25, 0.0, 0.25])
    assert touching_offset(lower, upper) == pytest.approx(0.25)
    assert contact_fraction(lower, upper, normal_offset=0.25) == 0.0  # one point
    assert contact_fraction(lower, upper, normal_offset=0.125) == pytest.approx(0.25, rel=1e-14)


def sawtooth(periods=7, wavelength=10e-3, angle_deg=20.0, dx=0.25e-3):
    """Triangular wave, troughs at x = k wavelength, flanks at +-angle."""
    x = np.arange(0, periods * wavelength + dx / 2, dx)
    phase = (x / wavelength) % 1.0
    return x, np.tan(np.radians(angle_deg)) * wavelength * np.minimum(phase, 1 - phase)


@pytest.mark.parametrize("u", [0.5e-3, 1.25e-3, 3.0e-3])
def test_patton_sawtooth_dilates_at_its_asperity_angle(u):
    # Rigid mated sawtooth faces sheared by u < wavelength / 2 ride up the rising flanks:
    # the dilation is u tan(i) (Patton), and the faces touch where x and x - u lie on
    # one rising flank: (wavelength / 2 - u) in each of the N periods of the overlap.
    wavelength, angle = 10e-3, 20.0
    face = sawtooth(wavelength=wavelength, angle_deg=angle)
    v = touching_offset(face, face, u)
    assert v == pytest.approx(u * np.tan(np.radians(angle)), rel=1e-9)
    gap = fracture_gap(face, face, shear_displacement=u, normal_offset=v)
    n = 7
    assert gap.length == pytest.approx(n * wavelength - u, rel=1e-12)
    assert gap.contact_length == pytest.approx(n * (wavelength / 2 - u), rel=1e-6)
    assert np.all(gap.aperture >= 0)


def test_sheared_faces_overlap_only_over_the_common_length():
    face = sawtooth()
    with pytest.raises(ValueError, match="do not overlap"):
        fracture_gap(face, face, shear_displacement=0.08)
    with pytest.raises(ValueError, match="normal_offset"):
        fracture_gap(face, face, normal_offset=np.nan)
    with pytest.raises(ValueError, match="increase strictly"):
        fracture_gap(([0.0, 1.0, 0.5], [0.0, 0.0, 0.0]), face)


def test_union_length_counts_overlaps_once():
    assert union_length([0.0, 0.5, 3.0], [1.0, 2.0, 4.0]) == pytest.approx(3.0)
    assert union_length([0.0, 2.0], [10.0, 3.0]) == pytest.approx(10.0)  # nested
    assert union_length([2.0, 0.0], [3.0, 1.0]) == pytest.approx(2.0)  # any order
    assert union_length([], []) == 0.0
    with pytest.raises(ValueError, match="interval 0 ends"):
        union_length([1.0], [0.5])


# ------------------------------------------------- the gap as a fracnet permeability
def test_gap_of_sheared_rough_faces_on_fracnet():
    from fracnet.trace import trace_permeability

    x, y = rough_profile(0.07, 13, seed=2)
    # Mated faces opened by v: the aperture is v everywhere, k = v^2 / 12 exactly.
    opened = fracture_gap((x, y), (x, y), normal_offset=30e-6)
    assert trace_permeability(opened.x, opened.aperture).permeability == pytest.approx(30e-6**2 / 12, rel=1e-9)
    # Sheared and resting on each other, plus a small opening: in series the cubic law
    # gives a_h^3 the harmonic mean of a^3, which lies between the cube of the smallest
    # aperture and that of the mean aperture (power means).
    for u in (0.3e-3, 1e-3, 3e-3):
        v = touching_offset((x, y), (x, y), u) + 2e-6
        gap = fracture_gap((x, y), (x, y), u, v)
        r = trace_permeability(gap.x, gap.aperture)
        assert gap.aperture.min() <= r.hydraulic_aperture <= gap.mean_aperture
        assert r.flow.converged


# ------------------------------------------------------------------ rough surfaces
def test_rough_surface_slices_have_the_1d_generators_roughness():
    # The surface has one scale for all its slices: the rms of the rows' Z2 is the
    # target exactly, and a slice's Z2 scatters about it (7 % on one 70 x 38 mm surface).
    # Over 12 surfaces the mean slice Z2 is within 2 % of the target (its spread over
    # seeds is 0.1 %; the mean of a root lies below the root of the mean by about half
    # the relative variance, 0.3 %).  The 1D generator's traces are scaled to the target
    # exactly; what the two must share is the spectrum's shape, seen in Z2 at a coarser
    # spacing: Z2(1 mm) / Z2(0.5 mm), 0.877 +- 0.026 (sd over 20 traces), agrees within
    # 0.03 (four standard errors of the traces' mean over 12 seeds, 0.0075 each).
    target = z2_from_jrc(14.62)
    ratio_1d, ratio_slices, means = [], [], []
    for seed in range(12):
        surface = rough_surface(0.07, 0.038, 14.62, seed=seed)
        z2s = surface.slice_z2()
        assert np.sqrt(np.mean(z2s**2)) == pytest.approx(target, rel=1e-12)
        means.append(z2s.mean())
        x, y = rough_profile(0.07, 14.62, seed=seed)
        ratio_1d.append(profile_z2(x, y, 1e-3) / profile_z2(x, y))
        for xs, ys in surface.slices(8)[1]:
            ys = ys - np.polyval(np.polyfit(xs, ys, 1), xs)
            ratio_slices.append(profile_z2(xs, ys, 1e-3) / profile_z2(xs, ys))
    assert np.mean(means) == pytest.approx(target, rel=0.02)
    assert np.mean(ratio_slices) == pytest.approx(np.mean(ratio_1d), abs=0.03)


@pytest.mark.parametrize("hurst", [0.5, 0.8])
def test_rough_surface_spectrum_slope_gives_hurst(hurst):
    # A slice of a 2D isotropic surface whose spectrum falls as |k|^-(2+2H) has the 1D
    # spectrum k^-(1+2H).  The periodogram of the rows (Hann window against the leakage
    # of a non-periodic trace), averaged over rows and 4 seeds, fitted in log-log over
    # wavenumbers 4 to 64 of a 512-sample row, gives H within 0.06 (measured 0.01-0.03
    # off; the window's leakage flattens the steepest spectra).
    slopes = []
    for seed in range(4):
        surface = rough_surface(0.0256, 0.0064, 10, hurst=hurst, dx=0.05e-3, seed=seed)
        rows = surface.height[:, :512]
        window = np.hanning(512)
        power = np.mean(np.abs(np.fft.rfft((rows - rows.mean(axis=1, keepdims=True)) * window, axis=1)) ** 2, axis=0)
        k = np.arange(4, 65)
        slopes.append(np.polyfit(np.log(k), np.log(power[k]), 1)[0])
    assert -(np.mean(slopes) + 1) / 2 == pytest.approx(hurst, abs=0.06)


def test_rough_surface_is_seeded_and_planar_at_jrc_0():
    a = rough_surface(0.02, 0.01, 10, seed=4)
    np.testing.assert_array_equal(a.height, rough_surface(0.02, 0.01, 10, seed=4).height)
    assert not np.allclose(a.height, rough_surface(0.02, 0.01, 10, seed=5).height)
    assert a.height.shape == (len(a.z), len(a.x)) == (21, 41)
    assert not np.any(rough_surface(0.02, 0.01, 0.0).height)
    # Slices at the grid rows nearest the centres of equal strips (1.25, 3.75, 6.25,
    # 8.75 mm, each half-way between two rows 0.5 mm apart: the first of the two), and
    # the positions returned are the rows' own.
    z, traces = a.slices(4)
    np.testing.assert_allclose(z, [1.0e-3, 3.5e-3, 6.0e-3, 8.5e-3])
    for zj, (_, y) in zip(z, traces):
        np.testing.assert_array_equal(y, a.height[int(np.argmin(np.abs(a.z - zj)))])
    assert a.z[a.row(1.3e-3)] == pytest.approx(1.5e-3)
    np.testing.assert_array_equal(slice_positions(0.038, 1), [0.019])


@pytest.mark.parametrize("kwargs, name", [
    (dict(jrc=21), "jrc"), (dict(hurst=1.0), "hurst"), (dict(width=0.0), "width"),
    (dict(dz=1.0), "dz"), (dict(dx=-1e-3), "dx"), (dict(length=0.8e-3, dx=0.1e-3), "length"),
])
def test_rough_surface_rejects_bad_input(kwargs, name):
    args = dict(length=0.02, width=0.01, jrc=10.0) | kwargs
    with pytest.raises(ValueError, match=name):
        rough_surface(**args)
    with pytest.raises(ValueError, match="n must be"):
        slice_positions(0.038, 0)
    with pytest.raises(ValueError, match="outside"):
        rough_surface(0.02, 0.01, 10).slice(0.02)
    with pytest.raises(ValueError, match="more than the surface's 21 grid rows"):
        rough_surface(0.02, 0.01, 10).slices(22)
    with pytest.raises(ValueError, match="one grid row"):
        rough_surface(0.02, 0.01, 10).slices(20)  # centres 0.5 mm apart, half-way between rows: ties
