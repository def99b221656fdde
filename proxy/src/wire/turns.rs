//! `Turns`: a conversation laid out as Anthropic and Gemini want it: the system text apart,
//! and consecutive turns of one role merged into one.

use serde_json::{Value, json};

/// Builds the turns of an upstream request from OpenAI's messages, in order.
#[derive(Debug, Default)]
pub struct Turns {
    system: Vec<String>,
    turns: Vec<(&'static str, Vec<Value>)>,
}

impl Turns {
    /// No turn yet.
    pub fn new() -> Turns {
        Turns::default()
    }

    /// Adds the text of a system (or developer) message.
    pub fn system(&mut self, text: String) {
        self.system.push(text);
    }

    /// Adds a turn of `role` with its blocks: none is no turn, and a turn of the same role as
    /// the last one joins it (both upstreams want the results of one tool-use turn together
    /// in the next user turn, and refuse two turns of one role in a row).
    pub fn push(&mut self, role: &'static str, blocks: Vec<Value>) {
        if blocks.is_empty() {
            return;
        }
        match self.turns.last_mut() {
            Some((last_role, last_blocks)) if *last_role == role => last_blocks.extend(blocks),
            _ => self.turns.push((role, blocks)),
        }
    }

    /// The system messages that have text, joined by a blank line; `None` when there is none.
    pub fn system_text(&self) -> Option<String> {
        let system: Vec<&str> =
            self.system.iter().map(String::as_str).filter(|s| !s.is_empty()).collect();
        (!system.is_empty()).then(|| system.join("\n\n"))
    }

    /// The turns as `{"role": ..., <blocks_key>: [...]}` objects.
    pub fn into_json(self, blocks_key: &str) -> Vec<Value> {
        self.turns
            .into_iter()
            .map(|(role, blocks)| {
                let mut turn = json!({ "role": role });
                turn[blocks_key] = Value::Array(blocks);
                turn
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_of_one_role_merge_and_empty_ones_vanish() {
        let mut turns = Turns::new();
        turns.system(String::new());
        turns.system("be brief".into());
        turns.system("use tools".into());
        turns.push("user", vec![json!("a")]);
        turns.push("user", vec![json!("b")]);
        turns.push("model", Vec::new());
        turns.push("model", vec![json!("c")]);
        turns.push("user", vec![json!("d")]);
        assert_eq!(turns.system_text().as_deref(), Some("be brief\n\nuse tools"));
        assert_eq!(
            turns.into_json("parts"),
            [
                json!({ "role": "user", "parts": ["a", "b"] }),
                json!({ "role": "model", "parts": ["c"] }),
                json!({ "role": "user", "parts": ["d"] }),
            ]
        );
        assert_eq!(Turns::new().system_text(), None);
    }
}
