//! Member cross-sections: a solid box, or a rolled I/H section as three
//! boxes (two flanges and a web), and the table of standard European
//! rolled sections that structure files may name (`section = "HEA 200"`).
//!
//! Dimensions of the table: EN 10365:2017 ("Hot rolled steel channels, I
//! and H sections — dimensions and masses"), the same figures as the
//! older Euronorm 19-57 (IPE) and Euronorm 53-62 (HE A, HE B), as
//! ArcelorMittal's sales programme lists them; h, b, t_w, t_f in mm,
//! stored here in cm. Root radii are left out: a foot stands on the flat
//! part of a face, and the boxes are the section without its fillets.

use crate::error::{Error, Result};

/// A member's cross-section, in the member's own frame: x along the
/// member, depth along y, width along z (cm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Section {
    /// A solid (or closed hollow: the robot sees the outside) rectangle.
    Box {
        /// Along z (cm).
        width: f64,
        /// Along y (cm).
        depth: f64,
    },
    /// An I or H section: flanges `width` wide and `flange` thick at
    /// y = ±(depth − flange)/2, a web `web` thick between them.
    I {
        /// Overall depth h along y (cm).
        depth: f64,
        /// Flange width b along z (cm).
        width: f64,
        /// Flange thickness t_f (cm).
        flange: f64,
        /// Web thickness t_w (cm).
        web: f64,
    },
}

/// Standard rolled sections: name, then h, b, t_w, t_f in mm (EN 10365).
const ROLLED_MM: &[(&str, [f64; 4])] = &[
    ("IPE 80", [80.0, 46.0, 3.8, 5.2]),
    ("IPE 100", [100.0, 55.0, 4.1, 5.7]),
    ("IPE 120", [120.0, 64.0, 4.4, 6.3]),
    ("IPE 140", [140.0, 73.0, 4.7, 6.9]),
    ("IPE 160", [160.0, 82.0, 5.0, 7.4]),
    ("IPE 180", [180.0, 91.0, 5.3, 8.0]),
    ("IPE 200", [200.0, 100.0, 5.6, 8.5]),
    ("IPE 220", [220.0, 110.0, 5.9, 9.2]),
    ("IPE 240", [240.0, 120.0, 6.2, 9.8]),
    ("IPE 270", [270.0, 135.0, 6.6, 10.2]),
    ("IPE 300", [300.0, 150.0, 7.1, 10.7]),
    ("IPE 330", [330.0, 160.0, 7.5, 11.5]),
    ("IPE 360", [360.0, 170.0, 8.0, 12.7]),
    ("IPE 400", [400.0, 180.0, 8.6, 13.5]),
    ("IPE 450", [450.0, 190.0, 9.4, 14.6]),
    ("IPE 500", [500.0, 200.0, 10.2, 16.0]),
    ("IPE 600", [600.0, 220.0, 12.0, 19.0]),
    ("HEA 100", [96.0, 100.0, 5.0, 8.0]),
    ("HEA 120", [114.0, 120.0, 5.0, 8.0]),
    ("HEA 140", [133.0, 140.0, 5.5, 8.5]),
    ("HEA 160", [152.0, 160.0, 6.0, 9.0]),
    ("HEA 180", [171.0, 180.0, 6.0, 9.5]),
    ("HEA 200", [190.0, 200.0, 6.5, 10.0]),
    ("HEA 220", [210.0, 220.0, 7.0, 11.0]),
    ("HEA 240", [230.0, 240.0, 7.5, 12.0]),
    ("HEA 260", [250.0, 260.0, 7.5, 12.5]),
    ("HEA 280", [270.0, 280.0, 8.0, 13.0]),
    ("HEA 300", [290.0, 300.0, 8.5, 14.0]),
    ("HEB 100", [100.0, 100.0, 6.0, 10.0]),
    ("HEB 120", [120.0, 120.0, 6.5, 11.0]),
    ("HEB 140", [140.0, 140.0, 7.0, 12.0]),
    ("HEB 160", [160.0, 160.0, 8.0, 13.0]),
    ("HEB 180", [180.0, 180.0, 8.5, 14.0]),
    ("HEB 200", [200.0, 200.0, 9.0, 15.0]),
    ("HEB 220", [220.0, 220.0, 9.5, 16.0]),
    ("HEB 240", [240.0, 240.0, 10.0, 17.0]),
    ("HEB 260", [260.0, 260.0, 10.0, 17.5]),
    ("HEB 280", [280.0, 280.0, 10.5, 18.0]),
    ("HEB 300", [300.0, 300.0, 11.0, 19.0]),
];

impl Section {
    /// The standard rolled section named `name` (`IPE 200`, `HEA 160`,
    /// `HEB 300`; case and spaces ignored), in cm.
    pub(crate) fn rolled(name: &str) -> Option<Section> {
        let key = |s: &str| s.to_ascii_uppercase().replace([' ', '-'], "");
        let wanted = key(name);
        ROLLED_MM
            .iter()
            .find(|(n, _)| key(n) == wanted)
            .map(|&(_, [h, b, tw, tf])| Section::I {
                depth: h / 10.0,
                width: b / 10.0,
                flange: tf / 10.0,
                web: tw / 10.0,
            })
    }

    /// The names of the standard rolled sections, in the table's order.
    pub(crate) fn rolled_names() -> impl Iterator<Item = &'static str> {
        ROLLED_MM.iter().map(|(n, _)| *n)
    }

    /// `Err` naming `key` unless every dimension is finite and > 0 and the
    /// parts fit: 2·t_f < h and t_w < b for an I section.
    pub(crate) fn validate(&self, key: &str) -> Result<()> {
        let dims: &[(&str, f64)] = match self {
            Section::Box { width, depth } => &[("width", *width), ("depth", *depth)],
            Section::I {
                depth,
                width,
                flange,
                web,
            } => &[
                ("depth", *depth),
                ("width", *width),
                ("flange", *flange),
                ("web", *web),
            ],
        };
        for &(name, v) in dims {
            if !(v.is_finite() && v > 0.0 && v <= crate::structure::MAX_COORDINATE_CM) {
                return Err(Error::invalid(
                    format!("{key}.{name}"),
                    format!("{v} cm: a section's dimensions are finite, > 0 and at most 10 km"),
                ));
            }
        }
        if let Section::I {
            depth,
            width,
            flange,
            web,
        } = *self
        {
            if 2.0 * flange >= depth {
                return Err(Error::invalid(
                    format!("{key}.flange"),
                    format!("two flanges of {flange} cm do not fit in a depth of {depth} cm"),
                ));
            }
            if web >= width {
                return Err(Error::invalid(
                    format!("{key}.web"),
                    format!("a web of {web} cm is not thinner than the flanges' width {width} cm"),
                ));
            }
        }
        Ok(())
    }

    /// The section's boxes in the member's frame: (name suffix, centre y
    /// (cm), size along y, size along z); the suffix is empty for a box.
    pub(crate) fn parts(&self) -> Vec<(&'static str, f64, f64, f64)> {
        match *self {
            Section::Box { width, depth } => vec![("", 0.0, depth, width)],
            Section::I {
                depth,
                width,
                flange,
                web,
            } => {
                let y = 0.5 * (depth - flange);
                vec![
                    ("top flange", y, flange, width),
                    ("bottom flange", -y, flange, width),
                    ("web", 0.0, depth - 2.0 * flange, web),
                ]
            }
        }
    }

    /// The widest face across the member (cm): the most room a sole has
    /// across it on any face of the section.
    pub(crate) fn widest_face(&self) -> f64 {
        match *self {
            Section::Box { width, depth } => width.max(depth),
            Section::I {
                depth,
                width,
                flange,
                ..
            } => width.max(depth - 2.0 * flange),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_holds_valid_sections_found_by_any_spelling() {
        for name in Section::rolled_names() {
            let s = Section::rolled(name).unwrap();
            s.validate(name).unwrap();
        }
        assert_eq!(
            Section::rolled("hea200"),
            Some(Section::I {
                depth: 19.0,
                width: 20.0,
                flange: 1.0,
                web: 0.65
            })
        );
        assert_eq!(Section::rolled("IPE 201"), None);
    }

    #[test]
    fn an_i_section_is_two_flanges_and_a_web_filling_its_depth() {
        let s = Section::rolled("IPE 200").unwrap();
        let parts = s.parts();
        assert_eq!(parts.len(), 3);
        let top = parts[0];
        let web = parts[2];
        // The top flange's outer face is at y = h/2; the web meets both
        // flanges' inner faces.
        assert!((top.1 + 0.5 * top.2 - 10.0).abs() < 1e-12);
        assert!((web.2 + 2.0 * top.2 - 20.0).abs() < 1e-12);
        let bad = Section::I {
            depth: 2.0,
            width: 10.0,
            flange: 1.0,
            web: 0.5,
        };
        assert!(bad.validate("section").is_err());
    }
}
