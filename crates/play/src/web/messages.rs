//! What the page of `tsl play --web` may send, each message checked before it reaches the
//! session, and what a refused one is told.

use serde::Deserialize;

use crate::Z_LIMIT;

/// The longest message read (bytes): a z of a few numbers and its tag fit many times over.
pub const MAX_MESSAGE_BYTES: usize = 4096;

/// One message from the page, as JSON: `{"type": "z", "z": [0.4]}`, `{"type": "reset"}`,
/// `{"type": "switch"}`, `{"type": "pause"}`, `{"type": "aspect", "ratio": 1.6}`, `{"type": "quit"}`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Message {
    /// The code held from now on (a stick's, the mouse's or the keys').
    Z { z: Vec<f64> },
    /// A new start, as `r` in the terminal.
    Reset,
    /// Hand control to the next agent, as Tab in the terminal.
    Switch,
    /// Pause or go on.
    Pause,
    /// The canvas's width over its height, so the world window fills it.
    Aspect { ratio: f64 },
    /// End the session (its record is written).
    Quit,
}

/// Reads and checks one message for a scene whose z has `latent_dim` numbers.
pub fn parse(text: &str, latent_dim: usize) -> Result<Message, String> {
    if text.len() > MAX_MESSAGE_BYTES {
        return Err(format!("a message of {} bytes (at most {MAX_MESSAGE_BYTES})", text.len()));
    }
    let message: Message = serde_json::from_str(text).map_err(|e| format!("malformed message: {e}"))?;
    match &message {
        Message::Z { z } if z.len() != latent_dim => {
            return Err(format!("field `z`: {} numbers, the scene's z has {latent_dim}", z.len()));
        }
        Message::Z { z } => {
            // Written so that a NaN is refused too.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            if let Some(v) = z.iter().find(|v| !(v.abs() <= Z_LIMIT)) {
                return Err(format!("field `z`: {v} is outside [-{Z_LIMIT}, {Z_LIMIT}]"));
            }
        }
        Message::Aspect { ratio } if !(0.25..=8.0).contains(ratio) => {
            return Err(format!("field `ratio`: {ratio} is outside [0.25, 8]"));
        }
        _ => {}
    }
    Ok(message)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn good_messages_are_read_and_bad_ones_refused_naming_the_field() {
        assert_eq!(parse(r#"{"type":"z","z":[0.5,-3]}"#, 2), Ok(Message::Z { z: vec![0.5, -3.0] }));
        assert_eq!(parse(r#"{"type":"switch"}"#, 1), Ok(Message::Switch));
        let refused = |text: &str, expected: &str| {
            let error = parse(text, 2).unwrap_err();
            assert!(error.contains(expected), "{text}: {error}");
        };
        refused("{", "malformed");
        refused(r#"{"type":"fly"}"#, "malformed");
        refused(r#"{"type":"z","z":[0.5,-3],"extra":1}"#, "malformed");
        refused(r#"{"type":"z","z":[0.5]}"#, "field `z`: 1 numbers");
        refused(r#"{"type":"z","z":[0.5,3.01]}"#, "outside [-3, 3]");
        refused(r#"{"type":"z","z":[0.5,1e999]}"#, "malformed");
        refused(r#"{"type":"aspect","ratio":0}"#, "field `ratio`");
        refused(&format!(r#"{{"type":"z","z":[{}0]}}"#, "0,".repeat(3000)), "bytes");
    }
}
