//! The SVG document of a figure, written by magfix itself: plotters lays
//! out the chart and calls this backend for each primitive (line, polyline,
//! rectangle, polygon, circle, text); the markup is ours, so a plotters
//! release can change the layout visibly but cannot change how the SVG is
//! written.
//!
//! A scatter is the one thing not written element by element: each run of
//! consecutive filled circles of one radius, colour and opacity (~100 bytes
//! a point as `<circle>`s) becomes one `<path>` of zero-length round-capped
//! segments (~15 bytes a point), which browsers draw as the same dots. That
//! keeps million-row reports at a few MB. Overlaps within a run do not
//! darken each other (one stroke, one opacity).

use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontStyle, FontTransform,
};
use std::fmt::Write as _;

/// The error of [`SvgWriter`]: writing into a `String` cannot fail.
#[derive(Debug)]
pub(crate) enum Never {}

impl std::fmt::Display for Never {
    fn fmt(&self, _: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {}
    }
}

impl std::error::Error for Never {}

type Result = std::result::Result<(), DrawingErrorKind<Never>>;

/// A run of filled circles being gathered into one path.
struct Dots {
    radius: u32,
    opacity: String,
    color: String,
    d: String,
}

/// A [`DrawingBackend`] writing one SVG document into a `String`.
pub(crate) struct SvgWriter<'a> {
    out: &'a mut String,
    size: (u32, u32),
    dots: Option<Dots>,
    closed: bool,
}

fn color(c: BackendColor) -> String {
    let (r, g, b) = c.rgb;
    format!("#{r:02X}{g:02X}{b:02X}")
}

fn opacity(c: BackendColor) -> String {
    format!("{}", c.alpha)
}

fn points(path: impl IntoIterator<Item = BackendCoord>) -> String {
    path.into_iter().fold(String::new(), |mut s, (x, y)| {
        let _ = write!(s, "{x},{y} ");
        s
    })
}

/// Appends `value` with XML's five special characters escaped, and the
/// letter before a [`USER_MARK`](crate::report::text::USER_MARK) as a
/// character reference (the mark dropped), as `report::escape` does.
fn escape_into(out: &mut String, value: &str) {
    // The last character pushed as itself, when it is an ASCII letter.
    let mut letter = None;
    for c in value.chars() {
        let mut next = None;
        match c {
            crate::report::text::USER_MARK => {
                if let Some(l) = letter {
                    out.pop();
                    let _ = write!(out, "&#{};", u32::from(l));
                }
            }
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            other => {
                out.push(other);
                next = other.is_ascii_alphabetic().then_some(other as u8);
            }
        }
        letter = next;
    }
}

impl<'a> SvgWriter<'a> {
    /// Starts a document of `size` pixels in `out`.
    pub(crate) fn new(out: &'a mut String, size: (u32, u32)) -> Self {
        let mut w = SvgWriter {
            out,
            size,
            dots: None,
            closed: false,
        };
        let (x, y) = size;
        let view = format!("0 0 {x} {y}");
        w.open(
            "svg",
            &[
                ("width", &x.to_string()),
                ("height", &y.to_string()),
                ("viewBox", &view),
                ("xmlns", "http://www.w3.org/2000/svg"),
            ],
            false,
        );
        w
    }

    /// Writes the pending run of dots, if any.
    fn flush_dots(&mut self) {
        if let Some(d) = self.dots.take() {
            let _ = writeln!(
                self.out,
                "<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-opacity=\"{}\" stroke-width=\"{}\" stroke-linecap=\"round\"/>",
                d.d,
                d.color,
                d.opacity,
                2.0 * f64::from(d.radius)
            );
        }
    }

    /// Writes an element's start tag (`empty`: self-closed).
    fn open(&mut self, tag: &str, attrs: &[(&str, &str)], empty: bool) {
        self.flush_dots();
        self.out.push('<');
        self.out.push_str(tag);
        for (key, value) in attrs {
            self.out.push(' ');
            self.out.push_str(key);
            self.out.push_str("=\"");
            escape_into(self.out, value);
            self.out.push('"');
        }
        self.out.push_str(if empty { "/>\n" } else { ">\n" });
    }
}

impl DrawingBackend for SvgWriter<'_> {
    type ErrorType = Never;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result {
        Ok(())
    }

    fn present(&mut self) -> Result {
        if !self.closed {
            self.flush_dots();
            self.out.push_str("</svg>\n");
            self.closed = true;
        }
        Ok(())
    }

    fn draw_pixel(&mut self, p: BackendCoord, c: BackendColor) -> Result {
        if c.alpha == 0.0 {
            return Ok(());
        }
        let (x, y) = (p.0.to_string(), p.1.to_string());
        self.open(
            "rect",
            &[
                ("x", &x),
                ("y", &y),
                ("width", "1"),
                ("height", "1"),
                ("stroke", "none"),
                ("opacity", &opacity(c)),
                ("fill", &color(c)),
            ],
            true,
        );
        Ok(())
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        s: &S,
    ) -> Result {
        let c = s.color();
        if c.alpha == 0.0 {
            return Ok(());
        }
        self.open(
            "line",
            &[
                ("opacity", &opacity(c)),
                ("stroke", &color(c)),
                ("stroke-width", &s.stroke_width().to_string()),
                ("x1", &from.0.to_string()),
                ("y1", &from.1.to_string()),
                ("x2", &to.0.to_string()),
                ("y2", &to.1.to_string()),
            ],
            true,
        );
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        s: &S,
        fill: bool,
    ) -> Result {
        let c = s.color();
        if c.alpha == 0.0 {
            return Ok(());
        }
        let (fill, stroke) = if fill {
            (color(c), "none".to_string())
        } else {
            ("none".to_string(), color(c))
        };
        self.open(
            "rect",
            &[
                ("x", &upper_left.0.to_string()),
                ("y", &upper_left.1.to_string()),
                ("width", &(bottom_right.0 - upper_left.0).to_string()),
                ("height", &(bottom_right.1 - upper_left.1).to_string()),
                ("opacity", &opacity(c)),
                ("fill", &fill),
                ("stroke", &stroke),
            ],
            true,
        );
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        s: &S,
    ) -> Result {
        let c = s.color();
        if c.alpha == 0.0 {
            return Ok(());
        }
        self.open(
            "polyline",
            &[
                ("fill", "none"),
                ("opacity", &opacity(c)),
                ("stroke", &color(c)),
                ("stroke-width", &s.stroke_width().to_string()),
                ("points", &points(path)),
            ],
            true,
        );
        Ok(())
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        s: &S,
    ) -> Result {
        let c = s.color();
        if c.alpha == 0.0 {
            return Ok(());
        }
        self.open(
            "polygon",
            &[
                ("opacity", &opacity(c)),
                ("fill", &color(c)),
                ("points", &points(path)),
            ],
            true,
        );
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        s: &S,
        fill: bool,
    ) -> Result {
        let c = s.color();
        if c.alpha == 0.0 {
            return Ok(());
        }
        if fill {
            let (op, col) = (opacity(c), color(c));
            let same = self
                .dots
                .as_ref()
                .is_some_and(|d| d.radius == radius && d.opacity == op && d.color == col);
            if !same {
                self.flush_dots();
                self.dots = Some(Dots {
                    radius,
                    opacity: op,
                    color: col,
                    d: String::new(),
                });
            }
            if let Some(d) = &mut self.dots {
                let _ = write!(d.d, "M{} {}h0", center.0, center.1);
            }
            return Ok(());
        }
        self.open(
            "circle",
            &[
                ("cx", &center.0.to_string()),
                ("cy", &center.1.to_string()),
                ("r", &radius.to_string()),
                ("opacity", &opacity(c)),
                ("fill", "none"),
                ("stroke", &color(c)),
                ("stroke-width", &s.stroke_width().to_string()),
            ],
            true,
        );
        Ok(())
    }

    fn draw_text<S: BackendTextStyle>(&mut self, text: &str, s: &S, pos: BackendCoord) -> Result {
        let c = s.color();
        if c.alpha == 0.0 {
            return Ok(());
        }
        let anchor = s.anchor();
        let text_anchor = match anchor.h_pos {
            HPos::Left => "start",
            HPos::Right => "end",
            HPos::Center => "middle",
        };
        let dy = match anchor.v_pos {
            VPos::Top => "0.76em",
            VPos::Center => "0.5ex",
            VPos::Bottom => "-0.5ex",
        };
        let (x, y) = pos;
        let mut attrs = vec![
            ("x", x.to_string()),
            ("y", y.to_string()),
            ("dy", dy.to_string()),
            ("text-anchor", text_anchor.to_string()),
            ("font-family", s.family().as_str().to_string()),
            // plotters' sizes are in its own units: 1.24 of them to a CSS pixel
            ("font-size", format!("{}", s.size() / 1.24)),
            ("opacity", opacity(c)),
            ("fill", color(c)),
        ];
        match s.style() {
            FontStyle::Normal => {}
            FontStyle::Bold => attrs.push(("font-weight", "bold".to_string())),
            other => attrs.push(("font-style", other.as_str().to_string())),
        }
        let angle = match s.transform() {
            FontTransform::Rotate90 => Some(90),
            FontTransform::Rotate180 => Some(180),
            FontTransform::Rotate270 => Some(270),
            FontTransform::None => None,
        };
        if let Some(a) = angle {
            attrs.push(("transform", format!("rotate({a}, {x}, {y})")));
        }
        let attrs: Vec<(&str, &str)> = attrs.iter().map(|(k, v)| (*k, v.as_str())).collect();
        self.open("text", &attrs, false);
        escape_into(self.out, text);
        self.out.push_str("\n</text>\n");
        Ok(())
    }
}

impl Drop for SvgWriter<'_> {
    fn drop(&mut self) {
        let _ = self.present();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    /// The document of `draw` on a 100 × 80 canvas.
    fn doc(draw: impl FnOnce(&DrawingArea<SvgWriter<'_>, plotters::coord::Shift>)) -> String {
        let mut s = String::new();
        {
            let root = SvgWriter::new(&mut s, (100, 80)).into_drawing_area();
            draw(&root);
            root.present().unwrap();
        }
        s
    }

    #[test]
    fn dots_become_one_path_per_run_of_one_style() {
        let grey = RGBColor(120, 120, 120).mix(0.5).filled();
        let s = doc(|a| {
            a.draw(&Circle::new((1, 2), 2, grey)).unwrap();
            a.draw(&Circle::new((3, 4), 2, grey)).unwrap();
            // transparent: nothing written, the run goes on
            a.draw(&Circle::new((9, 9), 2, TRANSPARENT.filled()))
                .unwrap();
            a.draw(&Circle::new((5, 6), 2, grey)).unwrap();
            a.draw(&Circle::new((5, 6), 4, RGBColor(213, 94, 0).filled()))
                .unwrap();
            a.draw(&Circle::new((7, 8), 4, BLACK)).unwrap();
            a.draw(&Circle::new((1, 1), 4, RGBColor(213, 94, 0).filled()))
                .unwrap();
        });
        assert_eq!(
            s,
            "<svg width=\"100\" height=\"80\" viewBox=\"0 0 100 80\" xmlns=\"http://www.w3.org/2000/svg\">\n\
             <path d=\"M1 2h0M3 4h0M5 6h0\" fill=\"none\" stroke=\"#787878\" stroke-opacity=\"0.5\" stroke-width=\"4\" stroke-linecap=\"round\"/>\n\
             <path d=\"M5 6h0\" fill=\"none\" stroke=\"#D55E00\" stroke-opacity=\"1\" stroke-width=\"8\" stroke-linecap=\"round\"/>\n\
             <circle cx=\"7\" cy=\"8\" r=\"4\" opacity=\"1\" fill=\"none\" stroke=\"#000000\" stroke-width=\"1\"/>\n\
             <path d=\"M1 1h0\" fill=\"none\" stroke=\"#D55E00\" stroke-opacity=\"1\" stroke-width=\"8\" stroke-linecap=\"round\"/>\n\
             </svg>\n"
        );
    }

    #[test]
    fn text_is_escaped_and_rotated() {
        let s = doc(|a| {
            let style = ("sans-serif", 12.4)
                .into_font()
                .transform(FontTransform::Rotate270)
                .color(&BLACK);
            a.draw_text("a <b> & 'c' \"d\"", &style, (10, 20)).unwrap();
        });
        let text = s.lines().nth(1).unwrap();
        assert!(text.starts_with("<text x=\"10\" y=\"20\" dy=\"0.76em\" text-anchor=\"start\" font-family=\"sans-serif\" font-size=\"10\""), "{text}");
        assert!(
            text.ends_with(" transform=\"rotate(270, 10, 20)\">"),
            "{text}"
        );
        assert_eq!(
            s.lines().nth(2),
            Some("a &lt;b&gt; &amp; &apos;c&apos; &quot;d&quot;")
        );
        assert_eq!(s.lines().nth(3), Some("</text>"));
        assert!(s.ends_with("</text>\n</svg>\n"));
    }
}
