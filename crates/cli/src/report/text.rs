//! The report's text: [`escape`] for HTML and XML, and [`user_text`],
//! which keeps the user's text that reads like a non-finite number (a group
//! named `NaN`) apart from the numbers the report formats, so that the
//! page's guard against printed non-finite numbers sees every number and
//! no label.

use std::fmt::Write as _;

/// Marks the letter before it as part of the user's text (a label, a file
/// or column name) that reads like a non-finite number: [`escape`] writes
/// that letter as a character reference, which a browser shows the same.
/// Put in place by [`user_text`]; never part of a number the report
/// formats.
pub(crate) const USER_MARK: char = '\u{E000}';

/// The user's text (a group, station, file or column name, a message
/// quoting one) as it goes into the report's plain text: each part that
/// reads like a non-finite number (a group named `NaN`, a column `-inf`)
/// gets `USER_MARK` after its first letter, so that the guard against
/// printed non-finite numbers (`output::find_non_finite_text`, on the text
/// and on the page) sees only the numbers the report formatted, and
/// [`escape`] shows the text unchanged.
///
/// ```
/// use magfix_cli::output::find_non_finite_text;
/// use magfix_cli::report::{escape, user_text};
/// assert_eq!(user_text("well 7"), "well 7");
/// let t = user_text("NaN, -inf");
/// assert!(find_non_finite_text(&t).is_none());
/// assert_eq!(escape(&t), "&#78;aN, -&#105;nf");
/// // A number the report formatted is not the user's: it stays visible.
/// assert!(find_non_finite_text(&escape(&format!("{t}: {}", f64::NAN))).is_some());
/// ```
pub fn user_text(s: &str) -> std::borrow::Cow<'_, str> {
    let Some(mut t) = crate::output::find_non_finite_text(s) else {
        return s.into();
    };
    let mut out = s.to_string();
    loop {
        // After the token's first letter (the sign stays before it); the
        // token no longer reads as a number, so the search moves on.
        let letter = t.offset + t.token.len() - 3;
        out.insert(letter + 1, USER_MARK);
        match crate::output::find_non_finite_text(&out) {
            Some(next) => t = next,
            None => return out.into(),
        }
    }
}

/// A message of the pipeline about group `label` (which it quotes as
/// `'label'`), with the label as [`user_text`]: the rest of the message
/// stays as it is, a number in it visible to the guard.
pub(crate) fn with_user_label(message: String, label: &str) -> String {
    match user_text(label) {
        std::borrow::Cow::Borrowed(_) => message,
        std::borrow::Cow::Owned(shown) => {
            message.replace(&format!("'{label}'"), &format!("'{shown}'"))
        }
    }
}

/// Escapes text for HTML and XML (element content and quoted attributes).
/// The letter before a `USER_MARK` (see [`user_text`]) is written as a
/// character reference, and the mark is dropped (one that follows no
/// letter, too). Nothing else is rewritten: a `NaN` or `inf` the report
/// formatted stays visible to the page's guard.
///
/// ```
/// use magfix_cli::report::escape;
/// assert_eq!(escape(r#"<a href="x">'&'</a>"#), "&lt;a href=&quot;x&quot;&gt;&#39;&amp;&#39;&lt;/a&gt;");
/// assert_eq!(escape("dip NaN°"), "dip NaN°");
/// ```
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    // The last character pushed as itself, when it is an ASCII letter.
    let mut letter = None;
    for c in s.chars() {
        let mut next = None;
        match c {
            USER_MARK => {
                if let Some(l) = letter {
                    out.pop();
                    let _ = write!(out, "&#{};", u32::from(l));
                }
            }
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            // Control characters other than tab/newline are not allowed in XML.
            c if c.is_control() && c != '\t' && c != '\n' => out.push('\u{fffd}'),
            c => {
                out.push(c);
                next = c.is_ascii_alphabetic().then_some(c as u8);
            }
        }
        letter = next;
    }
    out
}
