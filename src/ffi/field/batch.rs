//! Batched C calls: one call samples a field, converts coordinates or steps gliders at many
//! points, so that callers from Python, MATLAB or C pay the call overhead once per array.
//!
//! Conventions shared by every function here:
//! - inputs and outputs are arrays of `count` elements (structure of arrays for plain numbers,
//!   arrays of structs where a struct already exists), all provided by the caller; an array may
//!   be NULL only when `count` is 0 or it is documented as optional;
//! - `count` is at most [`OCEAN_NAV_BATCH_MAX_COUNT`]; `count == 0` is a successful no-op;
//! - every input is checked before anything is written: NaN or infinite coordinates fail the
//!   whole call with `INVALID_ARGUMENT` (the message names the first bad index) and leave the
//!   outputs untouched, exactly like the per-point call on that point;
//! - the results equal the per-point calls' results bit for bit (same code path);
//! - a large batch is split into contiguous chunks run on a few scoped threads
//!   ([`in_chunks`]); every point is computed by the same function as serially, so the
//!   outputs do not depend on the split (tested).

use super::geographic;
use crate::error::{Error, Result};
use crate::ffi::abi::read_options;
use crate::ffi::glider::{OceanNavGliderParams, OceanNavState};
use crate::ffi::status::{guard, OceanNavStatus};
use crate::ffi::{borrow, borrow_slice};
use crate::ffi::{OceanNavCurrentSample, OceanNavField};
use crate::fields::{CurrentSample, LatLon};
use crate::vehicle::GliderState;

/// Largest `count` a batched call accepts (2^30 points: 8 GiB per input array of doubles).
pub const OCEAN_NAV_BATCH_MAX_COUNT: usize = 1 << 30;

impl From<CurrentSample> for OceanNavCurrentSample {
    fn from(s: CurrentSample) -> Self {
        OceanNavCurrentSample {
            medium: s.medium as i32,
            reserved: 0,
            u_mps: s.velocity_mps[0],
            v_mps: s.velocity_mps[1],
            du_dx_per_s: s.jacobian_per_s[0][0],
            du_dy_per_s: s.jacobian_per_s[0][1],
            dv_dx_per_s: s.jacobian_per_s[1][0],
            dv_dy_per_s: s.jacobian_per_s[1][1],
        }
    }
}

/// Checks `count` against the bound.
fn check_count(count: usize) -> Result<()> {
    if count > OCEAN_NAV_BATCH_MAX_COUNT {
        return Err(Error::invalid(format!("count {count} exceeds OCEAN_NAV_BATCH_MAX_COUNT ({OCEAN_NAV_BATCH_MAX_COUNT})")));
    }
    Ok(())
}

/// Fails with the first non-finite value of `values`, naming the array and index.
fn ensure_all_finite(name: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(Error::invalid(format!("{name}[{k}] must be finite, got {}", values[k]))),
    }
}

/// Borrows `count` writable elements at `ptr` (NULL allowed when `count == 0`).
///
/// # Safety
/// `ptr` must be valid for `count` writes and not alias any input.
unsafe fn borrow_out<'a, T>(ptr: *mut T, count: usize, name: &'static str) -> Result<&'a mut [T]> {
    if count == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(Error::NullPointer(name));
    }
    // SAFETY: the caller guarantees `count` valid, exclusive elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, count) })
}

/// Like [`borrow_out`] for an optional output: NULL is `None`.
///
/// # Safety
/// As [`borrow_out`] when non-NULL.
unsafe fn borrow_out_optional<'a, T>(ptr: *mut T, count: usize) -> Option<&'a mut [T]> {
    if ptr.is_null() {
        None
    } else {
        // SAFETY: as `borrow_out`; a zero-length slice is made without reading the pointer.
        Some(if count == 0 { &mut [] } else { unsafe { std::slice::from_raw_parts_mut(ptr, count) } })
    }
}

/// A batch runs on more threads only with at least this many points per thread.
const POINTS_PER_THREAD: usize = 16_384;
/// At most this many threads for one batch.
const MAX_THREADS: usize = 4;

/// Threads for `count` points: bounded by the machine, [`MAX_THREADS`] and
/// [`POINTS_PER_THREAD`]; 1 runs on the calling thread.
fn threads_for(count: usize) -> usize {
    #[cfg(test)]
    if let Some(n) = tests::FORCED_THREADS.with(|t| t.get()) {
        return n;
    }
    let machine = std::thread::available_parallelism().map_or(1, |n| n.get());
    machine.min(MAX_THREADS).min(count / POINTS_PER_THREAD).max(1)
}

/// Runs `run(start, part)` over contiguous chunks of `count` points: `parts` holds the
/// outputs of all points and `split(parts, n)` cuts off the first `n` points' outputs. With
/// `threads > 1` the chunks run on scoped threads; the results come back in point order.
fn in_chunks<P: Send, R: Send>(
    count: usize,
    threads: usize,
    parts: P,
    split: impl Fn(P, usize) -> (P, P),
    run: impl Fn(usize, P) -> R + Sync,
) -> Vec<R> {
    if threads <= 1 {
        return vec![run(0, parts)];
    }
    let chunk = count.div_ceil(threads);
    let run = &run;
    std::thread::scope(|scope| {
        let mut handles = Vec::with_capacity(threads);
        let (mut rest, mut start) = (parts, 0);
        while start < count {
            let n = chunk.min(count - start);
            let (head, tail) = split(rest, n);
            rest = tail;
            let s = start;
            handles.push(scope.spawn(move || run(s, head)));
            start += n;
        }
        // A panic in a chunk is re-raised here, on the calling thread, where `guard` reports it.
        handles.into_iter().map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p))).collect()
    })
}

/// Splits an optional output holding `per` elements per point after `n` points.
fn split_optional<T>(v: Option<&mut [T]>, n: usize, per: usize) -> (Option<&mut [T]>, Option<&mut [T]>) {
    match v {
        None => (None, None),
        Some(v) => {
            let (a, b) = v.split_at_mut(n * per);
            (Some(a), Some(b))
        }
    }
}

/// The outputs of a coordinate batch: two coordinates and the optional statuses.
type ConversionOutputs<'a> = (&'a mut [f64], &'a mut [f64], Option<&'a mut [i32]>);

fn split_conversion(p: ConversionOutputs<'_>, n: usize) -> (ConversionOutputs<'_>, ConversionOutputs<'_>) {
    let (oa, ob, st) = p;
    let ((oa, ra), (ob, rb), (st, rs)) = (oa.split_at_mut(n), ob.split_at_mut(n), split_optional(st, n, 1));
    ((oa, ob, st), (ra, rb, rs))
}

/// The outputs of a glider step batch: states, the optional Jacobians (9 and 3 per vehicle)
/// and media.
type StepOutputs<'a> = (&'a mut [OceanNavState], Option<&'a mut [f64]>, Option<&'a mut [f64]>, Option<&'a mut [i32]>);

fn split_steps(p: StepOutputs<'_>, n: usize) -> (StepOutputs<'_>, StepOutputs<'_>) {
    let (next, a, b, m) = p;
    let ((next, rn), (a, ra), (b, rb), (m, rm)) =
        (next.split_at_mut(n), split_optional(a, n, 9), split_optional(b, n, 3), split_optional(m, n, 1));
    ((next, a, b, m), (rn, ra, rb, rm))
}

/// Samples the field at `count` points: `x_m[k]`, `y_m[k]` (local east-north metres) at time
/// `t_s[k]` (seconds from the field's start) into `samples[k]`, for `k < count`. Each sample
/// equals what `ocean_nav_field_sample` returns for that point; points on land or outside the
/// domain or time span are not errors: `samples[k].medium` says so.
///
/// All four arrays hold `count` elements (`count <= OCEAN_NAV_BATCH_MAX_COUNT`; 0 does
/// nothing). Returns `INVALID_ARGUMENT`, writing nothing, when a coordinate is NaN or
/// infinite (the message names the first such index) or `count` is too large, and
/// `NULL_POINTER` for a NULL array when `count > 0`.
#[no_mangle]
pub extern "C" fn ocean_nav_field_sample_batch(
    field: *const OceanNavField,
    x_m: *const f64,
    y_m: *const f64,
    t_s: *const f64,
    count: usize,
    samples: *mut OceanNavCurrentSample,
) -> OceanNavStatus {
    guard("ocean_nav_field_sample_batch", || {
        // SAFETY: valid handle or NULL.
        let field = unsafe { borrow(field, "field") }?;
        check_count(count)?;
        // SAFETY: the caller passes `count` valid elements per array (or NULL, refused).
        let (x, y, t) = unsafe { (borrow_slice(x_m, count, "x_m")?, borrow_slice(y_m, count, "y_m")?, borrow_slice(t_s, count, "t_s")?) };
        // SAFETY: as above, `count` writable elements.
        let out = unsafe { borrow_out(samples, count, "samples") }?;
        ensure_all_finite("x_m", x)?;
        ensure_all_finite("y_m", y)?;
        ensure_all_finite("t_s", t)?;
        let f = field.inner.as_ref();
        in_chunks(
            count,
            threads_for(count),
            out,
            |o, n| o.split_at_mut(n),
            |start, out| {
                for (k, o) in (start..).zip(out.iter_mut()) {
                    *o = f.sample(x[k], y[k], t[k]).into();
                }
            },
        );
        Ok(())
    })
}

/// Which conversion a batch runs.
#[derive(Clone, Copy)]
enum Conversion {
    LonLatToXy,
    XyToLonLat,
}

/// The shared body of the two coordinate batches: converts `(a[k], b[k])` into
/// `(out_a[k], out_b[k])`, marking the points that cannot be converted.
///
/// # Safety
/// The pointers follow the batch conventions (valid for `count` elements or NULL).
#[allow(clippy::too_many_arguments)]
unsafe fn convert_batch(
    field: *const OceanNavField,
    conversion: Conversion,
    names: [&'static str; 4],
    a: *const f64,
    b: *const f64,
    count: usize,
    out_a: *mut f64,
    out_b: *mut f64,
    point_status: *mut i32,
) -> Result<()> {
    // SAFETY: valid handle or NULL.
    let f = &unsafe { borrow(field, "field") }?.inner;
    check_count(count)?;
    // SAFETY: the caller passes `count` valid elements per array.
    let (a, b) = unsafe { (borrow_slice(a, count, names[0])?, borrow_slice(b, count, names[1])?) };
    // SAFETY: as above, writable, not aliasing the inputs.
    let (oa, ob) = unsafe { (borrow_out(out_a, count, names[2])?, borrow_out(out_b, count, names[3])?) };
    // SAFETY: as above.
    let statuses = unsafe { borrow_out_optional(point_status, count) };
    ensure_all_finite(names[0], a)?;
    ensure_all_finite(names[1], b)?;
    let f = f.as_ref();
    geographic(f)?;
    let parts = (oa, ob, statuses);
    let chunks = in_chunks(count, threads_for(count), parts, split_conversion, |start, (oa, ob, mut st)| {
        let (mut failed, mut first_failed) = (0usize, None);
        for (i, k) in (start..start + oa.len()).enumerate() {
            let converted = match conversion {
                Conversion::LonLatToXy => f.latlon_to_xy(LatLon { lon_deg: a[k], lat_deg: b[k] }),
                Conversion::XyToLonLat => f.xy_to_latlon(a[k], b[k]).map(|p| (p.lon_deg, p.lat_deg)),
            };
            let (va, vb, status) = match converted {
                Some((va, vb)) => (va, vb, OceanNavStatus::Ok),
                None => {
                    failed += 1;
                    first_failed.get_or_insert(k);
                    (f64::NAN, f64::NAN, OceanNavStatus::OutsideDomain)
                }
            };
            oa[i] = va;
            ob[i] = vb;
            if let Some(s) = st.as_deref_mut() {
                s[i] = status as i32;
            }
        }
        (failed, first_failed)
    });
    let failed: usize = chunks.iter().map(|c| c.0).sum();
    match chunks.iter().find_map(|c| c.1) {
        None => Ok(()),
        Some(k) => Err(Error::OutsideDomain(format!(
            "{failed} of {count} points cannot be converted on the plane of {} (the first is index {k}: ({}, {})); their outputs are NaN",
            f.describe(),
            a[k],
            b[k]
        ))),
    }
}

/// Converts `count` longitude/latitude pairs (degrees) to the field's plane (m):
/// `(lon_deg[k], lat_deg[k])` → `(x_m[k], y_m[k])`, each equal to what
/// `ocean_nav_field_lonlat_to_xy` returns for that point.
///
/// `point_status` (may be NULL) receives, per point, `OCEAN_NAV_STATUS_OK` or
/// `OCEAN_NAV_STATUS_OUTSIDE_DOMAIN` (90° of longitude or more from the reference, beyond the
/// poles). Such points are not fatal: every output is written, NaN for the points that cannot
/// be converted, and the call then returns `OUTSIDE_DOMAIN` (the message counts them and names
/// the first); it returns OK when every point converted.
///
/// Returns, writing nothing: `INVALID_ARGUMENT` for a field without a geographic reference, a
/// NaN or infinite input (the message names the first index) or `count >
/// OCEAN_NAV_BATCH_MAX_COUNT`; `NULL_POINTER` for a NULL array when `count > 0`.
#[no_mangle]
pub extern "C" fn ocean_nav_field_lonlat_to_xy_batch(
    field: *const OceanNavField,
    lon_deg: *const f64,
    lat_deg: *const f64,
    count: usize,
    x_m: *mut f64,
    y_m: *mut f64,
    point_status: *mut i32,
) -> OceanNavStatus {
    guard("ocean_nav_field_lonlat_to_xy_batch", || {
        let names = ["lon_deg", "lat_deg", "x_m", "y_m"];
        // SAFETY: the caller follows the batch conventions.
        unsafe { convert_batch(field, Conversion::LonLatToXy, names, lon_deg, lat_deg, count, x_m, y_m, point_status) }
    })
}

/// Converts `count` plane points (m) to longitude/latitude (degrees, longitude in [-180, 180)):
/// `(x_m[k], y_m[k])` → `(lon_deg[k], lat_deg[k])`, each equal to what
/// `ocean_nav_field_xy_to_lonlat` returns for that point.
///
/// `point_status` (may be NULL), the NaN outputs and the `OUTSIDE_DOMAIN` result for points
/// without a latitude/longitude work as in `ocean_nav_field_lonlat_to_xy_batch`, as do the
/// errors that write nothing (`INVALID_ARGUMENT`, `NULL_POINTER`).
#[no_mangle]
pub extern "C" fn ocean_nav_field_xy_to_lonlat_batch(
    field: *const OceanNavField,
    x_m: *const f64,
    y_m: *const f64,
    count: usize,
    lon_deg: *mut f64,
    lat_deg: *mut f64,
    point_status: *mut i32,
) -> OceanNavStatus {
    guard("ocean_nav_field_xy_to_lonlat_batch", || {
        let names = ["x_m", "y_m", "lon_deg", "lat_deg"];
        // SAFETY: the caller follows the batch conventions.
        unsafe { convert_batch(field, Conversion::XyToLonLat, names, x_m, y_m, count, lon_deg, lat_deg, point_status) }
    })
}

/// Advances `count` vehicles one step of `dt_s` seconds each through `field`: vehicle `k`
/// from `states[k]` at time `t_s[k]` under the command `turn_rates_radps[k]` (saturated at the
/// limit of `params`, shared by all). Each result equals what `ocean_nav_glider_step` returns
/// for that vehicle.
///
/// `next` receives `count` states. The optional outputs (each may be NULL) hold, per vehicle:
/// `jacobian_state` 9 doubles (∂next/∂state, row-major, order x, y, heading), so `9 * count`
/// in all, vehicle `k` at `9 * k`; `jacobian_control` 3 doubles (∂next/∂turn_rate, zero when
/// saturated), `3 * count` in all; `medium` one `OceanNavMedium` (at the new position: a
/// grounding or a departure is not an error), `count` in all.
///
/// Returns, writing nothing: `INVALID_ARGUMENT` for a non-finite state, command or time (the
/// message names the first index), dt <= 0 or non-finite, bad vehicle parameters, or `count >
/// OCEAN_NAV_BATCH_MAX_COUNT`; `NULL_POINTER` for a NULL required array when `count > 0`.
#[no_mangle]
pub extern "C" fn ocean_nav_glider_step_batch(
    field: *const OceanNavField,
    params: *const OceanNavGliderParams,
    states: *const OceanNavState,
    turn_rates_radps: *const f64,
    t_s: *const f64,
    count: usize,
    dt_s: f64,
    next: *mut OceanNavState,
    jacobian_state: *mut f64,
    jacobian_control: *mut f64,
    medium: *mut i32,
) -> OceanNavStatus {
    guard("ocean_nav_glider_step_batch", || {
        // SAFETY: valid pointers or NULL.
        let field = unsafe { borrow(field, "field") }?;
        // SAFETY: as above.
        let glider = unsafe { read_options(params, "params") }?.to_rust()?;
        check_count(count)?;
        crate::error::ensure_positive("dt_s", dt_s)?;
        // SAFETY: the caller passes `count` valid elements per array.
        let (states, rates, times) = unsafe {
            (
                borrow_slice(states, count, "states")?,
                borrow_slice(turn_rates_radps, count, "turn_rates_radps")?,
                borrow_slice(t_s, count, "t_s")?,
            )
        };
        // SAFETY: as above, writable and not aliasing the inputs; the optional arrays hold 9,
        // 3 and 1 elements per vehicle as documented (`count <= 2^30`, so no overflow).
        let (next, jac_state, jac_control, medium) = unsafe {
            (
                borrow_out(next, count, "next")?,
                borrow_out_optional(jacobian_state, 9 * count),
                borrow_out_optional(jacobian_control, 3 * count),
                borrow_out_optional(medium, count),
            )
        };
        for (k, s) in states.iter().enumerate() {
            for (name, v) in [("x_m", s.x_m), ("y_m", s.y_m), ("heading_rad", s.heading_rad)] {
                if !v.is_finite() {
                    return Err(Error::invalid(format!("states[{k}].{name} must be finite, got {v}")));
                }
            }
        }
        ensure_all_finite("turn_rates_radps", rates)?;
        ensure_all_finite("t_s", times)?;
        let f = field.inner.as_ref();
        let run = |start: usize, (next, mut jac_state, mut jac_control, mut medium): StepOutputs| -> Result<()> {
            for (i, k) in (start..start + next.len()).enumerate() {
                let state: GliderState = states[k].into();
                let lin = glider.step_linearised(f, &state, rates[k], times[k], dt_s).map_err(|e| match e {
                    Error::InvalidArgument(m) => Error::InvalidArgument(format!("vehicle {k}: {m}")),
                    Error::Internal(m) => Error::Internal(format!("vehicle {k}: {m}")),
                    other => other,
                })?;
                next[i] = lin.step.next.into();
                if let Some(a) = jac_state.as_deref_mut() {
                    for r in 0..3 {
                        for c in 0..3 {
                            a[9 * i + 3 * r + c] = lin.a[(r, c)];
                        }
                    }
                }
                if let Some(b) = jac_control.as_deref_mut() {
                    for r in 0..3 {
                        b[3 * i + r] = lin.b[r];
                    }
                }
                if let Some(m) = medium.as_deref_mut() {
                    m[i] = lin.step.medium as i32;
                }
            }
            Ok(())
        };
        // The first failing vehicle's error, as serially.
        in_chunks(count, threads_for(count), (next, jac_state, jac_control, medium), split_steps, run).into_iter().collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ffi::field::{
        ocean_nav_analytic_options_default, ocean_nav_field_free, ocean_nav_field_new_analytic, ocean_nav_field_sample,
    };
    use crate::ffi::field::{ocean_nav_field_lonlat_to_xy, ocean_nav_field_xy_to_lonlat};
    use crate::ffi::glider::{ocean_nav_glider_params_default, ocean_nav_glider_step};
    use crate::ffi::netcdf::ocean_nav_field_load_netcdf;
    use crate::fields::netcdf::tests::ocean_data;
    use std::ffi::CString;
    use std::mem::MaybeUninit;
    use std::ptr::{null, null_mut};

    thread_local! {
        /// Threads the batches on this test thread use (`None`: as in production).
        pub(super) static FORCED_THREADS: std::cell::Cell<Option<usize>> = const { std::cell::Cell::new(None) };
    }

    /// Every batch kind gives the same bits, statuses and messages whatever the split.
    #[test]
    fn results_do_not_depend_on_the_number_of_threads() {
        let path = CString::new(ocean_data("WCOFS_subset.nc").to_str().unwrap()).unwrap();
        let mut geo = null_mut();
        assert_eq!(ocean_nav_field_load_netcdf(path.as_ptr(), null(), &mut geo), OceanNavStatus::Ok);
        let vortex = vortex();
        let mut params = MaybeUninit::uninit();
        assert_eq!(ocean_nav_glider_params_default(params.as_mut_ptr()), OceanNavStatus::Ok);
        // SAFETY: written on success.
        let params = unsafe { params.assume_init() };
        let n = 1001;
        let lon: Vec<f64> = (0..n).map(|k| if k % 97 == 5 { 60.0 } else { -125.0 + 0.0013 * k as f64 }).collect();
        let lat: Vec<f64> = (0..n).map(|k| 44.0 + 0.0011 * k as f64).collect();
        let xs: Vec<f64> = (0..n).map(|k| -300.0 + 6.1 * k as f64).collect();
        let ys: Vec<f64> = (0..n).map(|k| 5200.0 - 5.3 * k as f64).collect();
        let ts: Vec<f64> = (0..n).map(|k| 7.0 * k as f64).collect();
        let states: Vec<OceanNavState> = (0..n).map(|k| OceanNavState { x_m: xs[k], y_m: ys[k], heading_rad: 0.01 * k as f64 }).collect();
        let rates: Vec<f64> = (0..n).map(|k| 1e-4 * k as f64 - 0.05).collect();
        let run = |threads: usize| {
            FORCED_THREADS.with(|t| t.set(Some(threads)));
            let (mut x, mut y, mut st) = (vec![0.0; n], vec![0.0; n], vec![-1; n]);
            let s1 =
                ocean_nav_field_lonlat_to_xy_batch(geo, lon.as_ptr(), lat.as_ptr(), n, x.as_mut_ptr(), y.as_mut_ptr(), st.as_mut_ptr());
            let m1 = {
                let mut buf = vec![0 as std::ffi::c_char; 1024];
                let mut needed = 0usize;
                assert_eq!(crate::ffi::ocean_nav_last_error(buf.as_mut_ptr(), buf.len(), &mut needed), OceanNavStatus::Ok);
                // SAFETY: NUL-terminated on success.
                unsafe { std::ffi::CStr::from_ptr(buf.as_ptr()) }.to_string_lossy().into_owned()
            };
            let (mut lo, mut la) = (vec![0.0; n], vec![0.0; n]);
            let s2 = ocean_nav_field_xy_to_lonlat_batch(geo, xs.as_ptr(), ys.as_ptr(), n, lo.as_mut_ptr(), la.as_mut_ptr(), null_mut());
            let mut samples = vec![OceanNavCurrentSample::default(); n];
            let s3 = ocean_nav_field_sample_batch(vortex, xs.as_ptr(), ys.as_ptr(), ts.as_ptr(), n, samples.as_mut_ptr());
            let mut next = vec![OceanNavState::default(); n];
            let (mut a, mut b, mut m) = (vec![0.0; 9 * n], vec![0.0; 3 * n], vec![-1; n]);
            let s4 = ocean_nav_glider_step_batch(
                vortex,
                &params,
                states.as_ptr(),
                rates.as_ptr(),
                ts.as_ptr(),
                n,
                20.0,
                next.as_mut_ptr(),
                a.as_mut_ptr(),
                b.as_mut_ptr(),
                m.as_mut_ptr(),
            );
            FORCED_THREADS.with(|t| t.set(None));
            let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<u64>>();
            let next: Vec<[u64; 3]> = next.iter().map(|s| [s.x_m.to_bits(), s.y_m.to_bits(), s.heading_rad.to_bits()]).collect();
            (
                [s1, s2, s3, s4],
                m1,
                [bits(&x), bits(&y), bits(&lo), bits(&la), bits(&a), bits(&b)],
                st,
                m,
                samples.iter().map(bits_of).collect::<Vec<_>>(),
                next,
            )
        };
        let serial = run(1);
        assert_eq!(serial.0, [OceanNavStatus::OutsideDomain, OceanNavStatus::Ok, OceanNavStatus::Ok, OceanNavStatus::Ok]);
        assert_eq!(serial.3.iter().filter(|&&s| s != 0).count(), (0..n).filter(|k| k % 97 == 5).count());
        for threads in [2, 3, 4, 7] {
            assert!(run(threads) == serial, "{threads} threads differ from the serial batch");
        }
        ocean_nav_field_free(geo);
        ocean_nav_field_free(vortex);
    }

    fn bits_of(s: &OceanNavCurrentSample) -> [u64; 7] {
        bits(s)
    }

    fn vortex() -> *mut OceanNavField {
        let mut o = MaybeUninit::uninit();
        assert_eq!(ocean_nav_analytic_options_default(2, o.as_mut_ptr()), OceanNavStatus::Ok);
        let mut field = null_mut();
        // SAFETY: written on success.
        let o = unsafe { o.assume_init() };
        assert_eq!(ocean_nav_field_new_analytic(&o, null(), 0, &mut field), OceanNavStatus::Ok);
        field
    }

    fn bits(s: &OceanNavCurrentSample) -> [u64; 7] {
        [
            s.medium as u64,
            s.u_mps.to_bits(),
            s.v_mps.to_bits(),
            s.du_dx_per_s.to_bits(),
            s.du_dy_per_s.to_bits(),
            s.dv_dx_per_s.to_bits(),
            s.dv_dy_per_s.to_bits(),
        ]
    }

    #[test]
    fn sample_batch_equals_per_point_and_checks_input() {
        let field = vortex();
        let n = 500;
        let x: Vec<f64> = (0..n).map(|k| -300.0 + 11.7 * k as f64).collect();
        let y: Vec<f64> = (0..n).map(|k| 5200.0 - 10.9 * k as f64).collect();
        let t: Vec<f64> = (0..n).map(|k| 13.0 * k as f64).collect();
        let mut out = vec![OceanNavCurrentSample::default(); n];
        assert_eq!(ocean_nav_field_sample_batch(field, x.as_ptr(), y.as_ptr(), t.as_ptr(), n, out.as_mut_ptr()), OceanNavStatus::Ok);
        for k in 0..n {
            let mut one = OceanNavCurrentSample::default();
            assert_eq!(ocean_nav_field_sample(field, x[k], y[k], t[k], &mut one), OceanNavStatus::Ok);
            assert_eq!(bits(&one), bits(&out[k]), "point {k}");
        }
        assert!(out.iter().any(|s| s.medium == 2), "some points lie outside the domain");
        let mut bad = x.clone();
        bad[7] = f64::NAN;
        let mut untouched = vec![OceanNavCurrentSample { u_mps: 42.0, ..Default::default() }; n];
        let s = ocean_nav_field_sample_batch(field, bad.as_ptr(), y.as_ptr(), t.as_ptr(), n, untouched.as_mut_ptr());
        assert_eq!(s, OceanNavStatus::InvalidArgument);
        assert!(untouched.iter().all(|s| s.u_mps == 42.0), "nothing written on error");
        assert_eq!(ocean_nav_field_sample_batch(field, null(), null(), null(), 0, null_mut()), OceanNavStatus::Ok);
        assert_eq!(ocean_nav_field_sample_batch(field, null(), y.as_ptr(), t.as_ptr(), n, out.as_mut_ptr()), OceanNavStatus::NullPointer);
        assert_eq!(ocean_nav_field_sample_batch(field, x.as_ptr(), y.as_ptr(), t.as_ptr(), n, null_mut()), OceanNavStatus::NullPointer);
        assert_eq!(
            ocean_nav_field_sample_batch(null(), x.as_ptr(), y.as_ptr(), t.as_ptr(), n, out.as_mut_ptr()),
            OceanNavStatus::NullPointer
        );
        // A huge count is refused before any pointer is read.
        let s = ocean_nav_field_sample_batch(field, x.as_ptr(), y.as_ptr(), t.as_ptr(), usize::MAX, out.as_mut_ptr());
        assert_eq!(s, OceanNavStatus::InvalidArgument);
        ocean_nav_field_free(field);
    }

    #[test]
    fn glider_step_batch_equals_per_point() {
        let field = vortex();
        let mut params = MaybeUninit::uninit();
        assert_eq!(ocean_nav_glider_params_default(params.as_mut_ptr()), OceanNavStatus::Ok);
        // SAFETY: written on success.
        let params = unsafe { params.assume_init() };
        let n = 64;
        let states: Vec<OceanNavState> = (0..n)
            .map(|k| OceanNavState { x_m: 100.0 + 77.0 * k as f64, y_m: 4900.0 - 70.0 * k as f64, heading_rad: 0.3 * k as f64 })
            .collect();
        let rates: Vec<f64> = (0..n).map(|k| 0.001 * k as f64 - 0.03).collect();
        let times: Vec<f64> = (0..n).map(|k| 40.0 * k as f64).collect();
        let mut next = vec![OceanNavState::default(); n];
        let (mut a, mut b, mut m) = (vec![0.0; 9 * n], vec![0.0; 3 * n], vec![-1; n]);
        let s = ocean_nav_glider_step_batch(
            field,
            &params,
            states.as_ptr(),
            rates.as_ptr(),
            times.as_ptr(),
            n,
            20.0,
            next.as_mut_ptr(),
            a.as_mut_ptr(),
            b.as_mut_ptr(),
            m.as_mut_ptr(),
        );
        assert_eq!(s, OceanNavStatus::Ok);
        for k in 0..n {
            let (mut one, mut a1, mut b1, mut m1) = (OceanNavState::default(), [0.0; 9], [0.0; 3], -1);
            let s = ocean_nav_glider_step(
                field,
                &params,
                &states[k],
                rates[k],
                times[k],
                20.0,
                &mut one,
                a1.as_mut_ptr(),
                b1.as_mut_ptr(),
                &mut m1,
            );
            assert_eq!(s, OceanNavStatus::Ok);
            assert_eq!(one, next[k]);
            assert_eq!(&a1[..], &a[9 * k..9 * k + 9]);
            assert_eq!(&b1[..], &b[3 * k..3 * k + 3]);
            assert_eq!(m1, m[k]);
        }
        // Optional outputs may be NULL; bad dt and non-finite states are refused.
        let s = ocean_nav_glider_step_batch(
            field,
            &params,
            states.as_ptr(),
            rates.as_ptr(),
            times.as_ptr(),
            n,
            20.0,
            next.as_mut_ptr(),
            null_mut(),
            null_mut(),
            null_mut(),
        );
        assert_eq!(s, OceanNavStatus::Ok);
        let s = ocean_nav_glider_step_batch(
            field,
            &params,
            states.as_ptr(),
            rates.as_ptr(),
            times.as_ptr(),
            n,
            0.0,
            next.as_mut_ptr(),
            null_mut(),
            null_mut(),
            null_mut(),
        );
        assert_eq!(s, OceanNavStatus::InvalidArgument);
        let mut bad = states.clone();
        bad[3].heading_rad = f64::INFINITY;
        let s = ocean_nav_glider_step_batch(
            field,
            &params,
            bad.as_ptr(),
            rates.as_ptr(),
            times.as_ptr(),
            n,
            20.0,
            next.as_mut_ptr(),
            null_mut(),
            null_mut(),
            null_mut(),
        );
        assert_eq!(s, OceanNavStatus::InvalidArgument);
        ocean_nav_field_free(field);
    }

    #[test]
    fn coordinate_batches_equal_per_point_and_mark_unplaceable_points() {
        let path = CString::new(ocean_data("WCOFS_subset.nc").to_str().unwrap()).unwrap();
        let mut field = null_mut();
        assert_eq!(ocean_nav_field_load_netcdf(path.as_ptr(), null(), &mut field), OceanNavStatus::Ok);
        let lon = [-124.9, -125.3, -123.8, 60.0, -124.1];
        let lat = [44.2, 43.9, 45.7, 44.0, 44.4];
        let n = lon.len();
        let (mut x, mut y, mut st) = (vec![0.0; n], vec![0.0; n], vec![-1; n]);
        let s = ocean_nav_field_lonlat_to_xy_batch(field, lon.as_ptr(), lat.as_ptr(), n, x.as_mut_ptr(), y.as_mut_ptr(), st.as_mut_ptr());
        assert_eq!(s, OceanNavStatus::OutsideDomain, "index 3 is too far from the reference");
        assert_eq!(st, [0, 0, 0, 11, 0]);
        assert!(x[3].is_nan() && y[3].is_nan());
        for k in [0, 1, 2, 4] {
            let (mut x1, mut y1) = (0.0_f64, 0.0_f64);
            assert_eq!(ocean_nav_field_lonlat_to_xy(field, lon[k], lat[k], &mut x1, &mut y1), OceanNavStatus::Ok);
            assert_eq!((x1.to_bits(), y1.to_bits()), (x[k].to_bits(), y[k].to_bits()));
        }
        let keep = [0usize, 1, 2, 4];
        let (xs, ys): (Vec<f64>, Vec<f64>) = keep.iter().map(|&k| (x[k], y[k])).unzip();
        let (mut lo, mut la) = (vec![0.0; 4], vec![0.0; 4]);
        let s = ocean_nav_field_xy_to_lonlat_batch(field, xs.as_ptr(), ys.as_ptr(), 4, lo.as_mut_ptr(), la.as_mut_ptr(), null_mut());
        assert_eq!(s, OceanNavStatus::Ok);
        for (q, &k) in keep.iter().enumerate() {
            let (mut lo1, mut la1) = (0.0_f64, 0.0_f64);
            assert_eq!(ocean_nav_field_xy_to_lonlat(field, xs[q], ys[q], &mut lo1, &mut la1), OceanNavStatus::Ok);
            assert_eq!((lo1.to_bits(), la1.to_bits()), (lo[q].to_bits(), la[q].to_bits()));
            assert!((lo[q] - lon[k]).abs() < 1e-9 && (la[q] - lat[k]).abs() < 1e-9);
        }
        let nan = [f64::NAN];
        let s = ocean_nav_field_xy_to_lonlat_batch(field, nan.as_ptr(), ys.as_ptr(), 1, lo.as_mut_ptr(), la.as_mut_ptr(), null_mut());
        assert_eq!(s, OceanNavStatus::InvalidArgument);
        let s =
            ocean_nav_field_xy_to_lonlat_batch(field, xs.as_ptr(), ys.as_ptr(), usize::MAX, lo.as_mut_ptr(), la.as_mut_ptr(), null_mut());
        assert_eq!(s, OceanNavStatus::InvalidArgument);
        ocean_nav_field_free(field);
        // An analytic field has no geographic reference.
        let analytic = vortex();
        let s = ocean_nav_field_lonlat_to_xy_batch(analytic, lon.as_ptr(), lat.as_ptr(), 1, x.as_mut_ptr(), y.as_mut_ptr(), null_mut());
        assert_eq!(s, OceanNavStatus::InvalidArgument);
        ocean_nav_field_free(analytic);
    }
}
