//! The cases of the atlas, one module each, in the page's order.

pub mod clipping;
pub mod creases;
pub mod flicker;
pub mod grazing;
pub mod highlight;
pub mod mach;
pub mod normals;
pub mod opposite;
pub mod sizes;
pub mod slivers;

use crate::Atlas;

/// A case's generator: writes its figures and sets its page keys.
pub type Generate = fn(&mut Atlas) -> Result<(), String>;

/// Every case, by name, in the page's order.
pub const ALL: &[(&str, Generate)] = &[
    ("highlight", highlight::generate),
    ("opposite", opposite::generate),
    ("grazing", grazing::generate),
    ("slivers", slivers::generate),
    ("creases", creases::generate),
    ("sizes", sizes::generate),
    ("flicker", flicker::generate),
    ("mach", mach::generate),
    ("clipping", clipping::generate),
    ("normals", normals::generate),
];
