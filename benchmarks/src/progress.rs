//! Progress reporting for long runs, decoupled from the work being reported.
//!
//! Work functions take `&dyn Progress` and call [`Progress::started`] once, then
//! [`Progress::advanced`] as items complete (from any thread), then
//! [`Progress::finished`]. The CLI passes a [`Bar`]; tests pass [`Silent`] or
//! [`Recorder`].

use std::io::IsTerminal;
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Observer of a long run. Implementations must be cheap and thread-safe.
pub trait Progress: Send + Sync {
    /// The run has `total` items.
    fn started(&self, total: u64);
    /// `n` more items are done; `label` names the last one.
    fn advanced(&self, n: u64, label: &str);
    /// The run is over (successfully or not).
    fn finished(&self);
}

/// Reports nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct Silent;

impl Progress for Silent {
    fn started(&self, _total: u64) {}
    fn advanced(&self, _n: u64, _label: &str) {}
    fn finished(&self) {}
}

/// One observed event, as recorded by [`Recorder`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    /// `started(total)`.
    Started(u64),
    /// `advanced(n, label)`.
    Advanced(u64, String),
    /// `finished()`.
    Finished,
}

/// Records every event (for tests).
#[derive(Debug, Default)]
pub struct Recorder {
    events: Mutex<Vec<Event>>,
}

impl Recorder {
    /// The events so far, in arrival order.
    pub fn events(&self) -> Vec<Event> {
        self.events.lock().map(|e| e.clone()).unwrap_or_default()
    }

    fn push(&self, e: Event) {
        if let Ok(mut v) = self.events.lock() {
            v.push(e);
        }
    }
}

impl Progress for Recorder {
    fn started(&self, total: u64) {
        self.push(Event::Started(total));
    }
    fn advanced(&self, n: u64, label: &str) {
        self.push(Event::Advanced(n, label.to_string()));
    }
    fn finished(&self) {
        self.push(Event::Finished);
    }
}

/// An indicatif progress bar on stderr; hidden when `quiet` or stderr is not a terminal,
/// so logs and pipes stay clean.
pub struct Bar {
    bar: ProgressBar,
}

impl Bar {
    /// A bar prefixed with `what` (e.g. "generate").
    pub fn new(what: &str, quiet: bool) -> Self {
        let visible = !quiet && std::io::stderr().is_terminal();
        let target = if visible {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        let bar = ProgressBar::with_draw_target(Some(0), target).with_prefix(what.to_string());
        if let Ok(style) = ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} {elapsed_precise} eta {eta} {msg}",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        Bar { bar }
    }

    /// Whether the bar draws anything.
    pub fn is_hidden(&self) -> bool {
        self.bar.is_hidden()
    }
}

impl Progress for Bar {
    fn started(&self, total: u64) {
        self.bar.set_length(total);
        self.bar.set_position(0);
    }
    fn advanced(&self, n: u64, label: &str) {
        self.bar.set_message(label.to_string());
        self.bar.inc(n);
    }
    fn finished(&self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quiet_bar_is_hidden_and_usable() {
        let b = Bar::new("test", true);
        assert!(b.is_hidden());
        b.started(3);
        b.advanced(2, "x");
        b.finished();
    }

    #[test]
    fn bar_is_visible_only_on_a_terminal() {
        let b = Bar::new("test", false);
        assert_eq!(b.is_hidden(), !std::io::stderr().is_terminal());
    }

    #[test]
    fn recorder_keeps_order() {
        let r = Recorder::default();
        r.started(2);
        r.advanced(1, "a");
        r.finished();
        assert_eq!(
            r.events(),
            vec![
                Event::Started(2),
                Event::Advanced(1, "a".into()),
                Event::Finished
            ]
        );
    }
}
