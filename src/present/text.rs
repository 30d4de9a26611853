//! Plain text beside a table: `#` comment lines wrapped to a width, and the lines a time-domain
//! table says of the contacts ([`contact_lines`]), written the same way by every front end.

use crate::study::simulate::{contact_flights, Contact, Contacts};
use crate::units::significant;

/// `text` as `#` comment lines of at most `width` characters, broken between words (a word
/// longer than a line stands alone on its line); continuation lines are indented.
pub fn wrap_comment(text: &str, width: usize) -> String {
    let mut out = String::new();
    let mut line = String::from("#");
    for word in text.split_whitespace() {
        if line.chars().count() + 1 + word.chars().count() > width && line.len() > 4 {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#  ");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
    out
}

/// The comment lines of the contacts: the cushion's peak compression beside its thickness, each
/// tyre's least force, and with unilateral contacts when each was released (wrapped to `width`).
pub fn contact_lines(c: &Contacts, width: usize) -> String {
    let human = |x: f64| significant(x, 4);
    let cu = &c.cushion;
    let mm = |x: f64| human(x * 1e3);
    let mut s = format!(
        "# cushion compression: peak {} mm at {} s (static sag {} mm + dynamic {} mm)\n#   {}\n",
        mm(cu.peak_m),
        human(cu.peak_time_s),
        mm(cu.static_sag_m),
        mm(cu.peak_m - cu.static_sag_m),
        match cu.thickness_m {
            Some(t) => format!(
                "thickness {} mm, margin {} mm{}",
                mm(t),
                mm(t - cu.peak_m),
                if cu.bottomed.is_empty() {
                    ""
                } else {
                    ": BOTTOMS OUT"
                }
            ),
            None => "no thickness_mm in the catalogue to compare it with".into(),
        }
    );
    for t in &c.tyres {
        s.push_str(&format!(
            "# {} contact force: static share {} N, least {} N at {} s{}\n",
            t.link,
            human(t.static_force_n),
            human(t.min_force_n),
            human(t.min_time_s),
            if t.lift_offs.is_empty() || c.model == Contact::Unilateral {
                ""
            } else {
                "\n#   the wheel would leave the ground (see the warning)"
            }
        ));
    }
    if c.model == Contact::Unilateral {
        s.push_str("# contacts unilateral (tyres and cushion push, never pull)");
        let flights = contact_flights(c);
        if flights.is_empty() {
            s.push_str(": none released\n");
        } else {
            s.push('\n');
            for f in flights {
                s.push_str(&wrap_comment(&f, width));
            }
        }
    }
    s
}
