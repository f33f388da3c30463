//! Marker shapes for scatter points, as closed outlines in pixel offsets around the point.

/// A marker shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A circle (16-gon).
    Circle,
    /// An upward triangle, its base two thirds of the radius below the centre.
    Triangle,
    /// An axis-aligned square.
    Square,
    /// A square standing on a corner.
    Diamond,
}

/// The order in which series cycle through the shapes.
pub const MARKERS: [Marker; 4] = [
    Marker::Circle,
    Marker::Square,
    Marker::Triangle,
    Marker::Diamond,
];

impl Marker {
    /// The shape of series number `i` (cycling through [`MARKERS`]).
    pub fn nth(i: usize) -> Marker {
        MARKERS[i % MARKERS.len()]
    }

    /// The closed outline of the marker of radius `r` pixels, centred on the anchor, in pixel
    /// offsets (the first point repeated at the end).
    pub fn path(self, r: i32) -> Vec<(i32, i32)> {
        match self {
            Marker::Circle => (0..=16)
                .map(|k| {
                    let a = k as f64 * std::f64::consts::TAU / 16.0;
                    (
                        (r as f64 * a.cos()).round() as i32,
                        (r as f64 * a.sin()).round() as i32,
                    )
                })
                .collect(),
            Marker::Square => vec![(-r, -r), (r, -r), (r, r), (-r, r), (-r, -r)],
            Marker::Triangle => {
                let r = r + 1;
                vec![(0, -r), (r, r * 2 / 3), (-r, r * 2 / 3), (0, -r)]
            }
            Marker::Diamond => {
                let r = r + 1;
                vec![(0, -r), (r, 0), (0, r), (-r, 0), (0, -r)]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outlines_are_closed() {
        for m in MARKERS {
            let p = m.path(5);
            assert_eq!(p.first(), p.last(), "{m:?}");
        }
        assert_eq!(Marker::nth(5), Marker::Square);
    }
}
