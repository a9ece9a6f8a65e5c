//! The render methods, named once.
//!
//! Every front end (the scene file's `render.method`, the command line's `--method`, the
//! viewer's menu, the page, the benchmarks) names a method through [`Method`]: its
//! [`Method::name`] is the only place a method's name is written, and parsing an unknown name
//! is an error that names the choices. Which GPU pass draws a method is the GPU crate's
//! business (`airlight_gpu::beams::Kernel::of`); this type says only what exists and where it
//! runs.
//!
//! Uses: `error`; used by: `crate`, `scene`.

use std::fmt;
use std::str::FromStr;

/// A way to render a scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// The converged CPU reference (adaptive quadrature of the single-scattering integral,
    /// exact shadow rays): the answer every other method is judged by.
    Reference,
    /// The paper's sampling-plane method (Dobashi, Yamamoto and Nishita 2002) on the GPU, fused
    /// into one compute pass per frame; its presets integrate exact lit intervals (ours).
    Dobashi2002,
    /// The same mathematics as the paper's hardware pipeline: one additively blended
    /// full-screen draw per plane and sub-plane.
    Dobashi2002Planes,
    /// The previous method (Dobashi, Nishita et al. 2000): uniform sampling planes with the
    /// smooth part on a screen lattice.
    Dobashi2000,
    /// Interleaved sampling (Keller and Heidrich 2001) of the same planes.
    Interleaved,
    /// Per-pixel ray marching with shadow-map lookups (uniform or equiangular steps).
    Raymarch,
}

impl Method {
    /// Every method, in the order menus and help list them.
    pub const ALL: [Method; 6] = [
        Method::Reference,
        Method::Dobashi2002,
        Method::Dobashi2002Planes,
        Method::Dobashi2000,
        Method::Interleaved,
        Method::Raymarch,
    ];

    /// The methods that run on the GPU.
    pub const GPU: [Method; 5] =
        [Method::Dobashi2002, Method::Dobashi2002Planes, Method::Dobashi2000, Method::Interleaved, Method::Raymarch];

    /// The name in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Reference => "reference",
            Method::Dobashi2002 => "dobashi2002",
            Method::Dobashi2002Planes => "dobashi2002-planes",
            Method::Dobashi2000 => "dobashi2000",
            Method::Interleaved => "interleaved",
            Method::Raymarch => "raymarch",
        }
    }

    /// Every method's name, in the order of [`Method::ALL`].
    pub fn names() -> Vec<&'static str> {
        Method::ALL.iter().map(|m| m.name()).collect()
    }

    /// Whether the method runs on the GPU (all but the reference).
    pub fn on_gpu(self) -> bool {
        self != Method::Reference
    }

    /// Whether the method draws a sky (an atmosphere without lights): the reference and the
    /// paper's method, fused or as blended planes.
    pub fn draws_skies(self) -> bool {
        matches!(self, Method::Reference | Method::Dobashi2002 | Method::Dobashi2002Planes)
    }

    /// The GPU method that stands in for this one where a GPU must draw (the viewer, the page):
    /// the method itself, or dobashi2002 for the reference.
    pub fn on_gpu_or_default(self) -> Method {
        if self.on_gpu() {
            self
        } else {
            Method::Dobashi2002
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    /// "unknown value "x"; did you mean "y"?" or the list of the names.
    type Err = String;

    fn from_str(s: &str) -> Result<Method, String> {
        Method::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| crate::error::unknown_name(s, &Method::names()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_are_distinct() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>(), Ok(m));
            assert_eq!(m.to_string(), m.name());
        }
        let mut names = Method::names();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), Method::ALL.len());
        assert_eq!(Method::GPU.len(), Method::ALL.iter().filter(|m| m.on_gpu()).count());
        assert!(Method::GPU.iter().all(|m| m.on_gpu()));
    }

    #[test]
    fn an_unknown_name_is_an_error_naming_the_choices() {
        let e = "raymarching".parse::<Method>().unwrap_err();
        assert!(e.contains("did you mean \"raymarch\""), "{e}");
        let e = "xyz".parse::<Method>().unwrap_err();
        for m in Method::ALL {
            assert!(e.contains(m.name()), "{e}");
        }
    }
}
