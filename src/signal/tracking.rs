//! The order-tracking pipelines a user calls: angle plan → blocks → method, for order functions and maps.

use crate::error::{Error, Result};
use crate::limits::check_alloc;
use crate::named::Named;
use crate::signal::angle::ShaftAngle;
use crate::signal::order::{check_order_band, check_orders, cot, order_map, Amplitude, Blocks, OrderNames};
use crate::signal::resample::{default_spr, AnglePlan};
use crate::signal::tvdft::{tvdft, SampleAngles};
use crate::signal::vold_kalman::{vold_kalman, Bandwidth};
use ndarray::{Array3, ArrayView2};
use rustfft::num_complex::Complex64;

/// Angle grid and block options shared by order maps and order functions.
#[derive(Debug, Clone, Copy)]
pub struct BlockOptions {
    /// Samples per revolution of the angle grid (None: [`default_spr`] of the highest order needed).
    pub spr: Option<usize>,
    /// Alias-free order bandwidth of the resampling (None: the limit of `spr`).
    pub max_order: Option<f64>,
    pub revs_per_block: f64,
    pub overlap: f64,
    pub speed_floor: f64,
}

/// How an order function is estimated.
#[derive(Debug, Clone, Copy)]
pub enum Method {
    /// Resample to angle, block DFT at the exact order.
    Cot,
    /// Time-variant DFT on the original samples; `compensate` solves all orders jointly per block.
    Tvdft { compensate: bool },
    /// Joint Vold–Kalman envelopes read at the block centres.
    VoldKalman {
        bandwidth: Bandwidth,
        decimation: Option<usize>,
    },
}

/// A [`Method`] by name, before its options.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MethodKind {
    Cot,
    Tvdft,
    VoldKalman,
}

impl Named for MethodKind {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("cot", MethodKind::Cot),
        ("tvdft", MethodKind::Tvdft),
        ("vold_kalman", MethodKind::VoldKalman),
    ];
}

impl Method {
    /// The method `kind` with the options it reads: `compensate` (joint estimation, "tvdft"), the Vold–Kalman
    /// bandwidth (exactly one of `bandwidth_hz` [Hz] and `bandwidth_orders`, see [`Bandwidth::from_options`]) and
    /// `decimation` (samples per envelope node); the others are ignored.
    pub fn new(
        kind: MethodKind,
        compensate: bool,
        bandwidth_hz: Option<f64>,
        bandwidth_orders: Option<f64>,
        decimation: Option<usize>,
    ) -> Result<Self> {
        // An option the method does not read is still checked: a bad value is never silently ignored.
        for (name, v) in [("bandwidth_hz", bandwidth_hz), ("bandwidth_orders", bandwidth_orders)] {
            if let Some(v) = v {
                crate::error::check::positive(name, v)?;
            }
        }
        if decimation == Some(0) {
            return Err(Error::arg("decimation", "must be >= 1"));
        }
        Ok(match kind {
            MethodKind::Cot => Method::Cot,
            MethodKind::Tvdft => Method::Tvdft { compensate },
            MethodKind::VoldKalman => Method::VoldKalman {
                bandwidth: Bandwidth::from_options(bandwidth_hz, bandwidth_orders)?,
                decimation,
            },
        })
    }
}

/// Order functions of several orders and channels on common blocks.
#[derive(Debug, Clone)]
pub struct OrderFunctions {
    pub blocks: Blocks,
    /// (channels, orders, blocks), peak convention, unit of x; phase referenced to θ = 0.
    pub values: Array3<Complex64>,
    pub spr: usize,
    pub max_order: f64,
}

/// The angle grid for orders up to `top_order` (already checked against the usable band).
fn plan_for(angle: &ShaftAngle, fs: f64, n: usize, top_order: f64, opt: &BlockOptions) -> Result<AnglePlan> {
    let spr = opt
        .spr
        .unwrap_or_else(|| default_spr(opt.max_order.unwrap_or(top_order).max(top_order)));
    AnglePlan::new(angle, fs, n, spr, opt.max_order, opt.speed_floor)
}

/// Complex order functions of `orders` for every channel of `x` (channels × samples).
pub fn order_functions(
    angle: &ShaftAngle,
    x: ArrayView2<f64>,
    fs: f64,
    orders: &[f64],
    opt: BlockOptions,
    method: Method,
) -> Result<OrderFunctions> {
    if orders.is_empty() {
        return Err(Error::arg("order", "no order given"));
    }
    let (nc, ns) = x.dim();
    if nc == 0 {
        return Err(Error::arg("x", "has no channels"));
    }
    crate::error::check::all_finite("x", x.as_standard_layout().as_slice().expect("standard layout"))?;
    let names: OrderNames = ("order", "compensate");
    check_order_band(names, orders, angle, fs)?;
    if let Some(m) = opt.max_order {
        check_order_band(("max_order", "max_order"), &[m], angle, fs)?;
    }
    let top = orders.iter().copied().fold(0.0, f64::max);
    let plan = plan_for(angle, fs, ns, top, &opt)?;
    check_orders(names, orders, &plan)?;
    let blocks = Blocks::new(&plan, angle, opt.revs_per_block, opt.overlap)?;
    // The result, (channels, orders, blocks) complex; the TVDFT also holds a phasor per order and sample.
    let size_name = if orders.len() > 1 { "compensate" } else { "overlap" };
    check_alloc(size_name, (nc * orders.len()) as f64 * blocks.len() as f64, 16)?;
    if let Method::Tvdft { .. } = method {
        check_alloc(size_name, orders.len() as f64 * ns as f64, 16)?;
    }
    let values = match method {
        Method::Cot => {
            let y = plan.resample(x)?;
            cot(&plan, y.view(), &blocks, orders)
        }
        Method::Tvdft { compensate } => {
            let s = SampleAngles::new(angle, fs, ns)?;
            tvdft(&s, x, &blocks, blocks.nb as f64 / plan.spr() as f64, orders, compensate)?
        }
        Method::VoldKalman { bandwidth, decimation } => {
            let s = SampleAngles::new(angle, fs, ns)?;
            let env = vold_kalman(&s, x, fs, orders, bandwidth, decimation)?;
            let pos: Vec<f64> = blocks.time.iter().map(|t| t * fs).collect();
            env.at_positions(&pos)
        }
    };
    Ok(OrderFunctions {
        blocks,
        values,
        spr: plan.spr(),
        max_order: plan.max_order(),
    })
}

/// An rpm–order map: magnitudes at orders k/N_rev ≤ `map_order` for every block and channel.
#[derive(Debug, Clone)]
pub struct OrderMap {
    pub orders: Vec<f64>,
    pub blocks: Blocks,
    /// (channels, orders, blocks) in the chosen amplitude convention.
    pub values: Array3<f64>,
    pub spr: usize,
    pub revs_per_block: f64,
}

/// The order map of every channel of `x` up to `map_order`.
pub fn order_map_of(
    angle: &ShaftAngle,
    x: ArrayView2<f64>,
    fs: f64,
    map_order: f64,
    opt: BlockOptions,
    amplitude: Amplitude,
) -> Result<OrderMap> {
    crate::error::check::positive("max_order", map_order)?;
    let (nc, ns) = x.dim();
    if nc == 0 {
        return Err(Error::arg("x", "has no channels"));
    }
    let opt = BlockOptions {
        max_order: Some(opt.max_order.unwrap_or(map_order)),
        ..opt
    };
    let names: OrderNames = ("max_order", "max_order");
    check_order_band(names, &[map_order], angle, fs)?;
    let plan = plan_for(angle, fs, ns, map_order, &opt)?;
    check_orders(names, &[map_order], &plan)?;
    let blocks = Blocks::new(&plan, angle, opt.revs_per_block, opt.overlap)?;
    // The map, (channels, orders, blocks) (and a block-major scratch of the same size).
    let lines = (map_order * blocks.nb as f64 / plan.spr() as f64).floor() + 1.0;
    check_alloc("max_order", nc as f64 * lines * blocks.len() as f64, 8)?;
    let y = plan.resample(x)?;
    let (orders, values) = order_map(&plan, y.view(), &blocks, map_order, amplitude);
    let revs_per_block = blocks.nb as f64 / plan.spr() as f64;
    Ok(OrderMap {
        orders,
        blocks,
        values,
        spr: plan.spr(),
        revs_per_block,
    })
}
