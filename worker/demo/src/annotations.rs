//! A demo's annotations, kept apart from the demo: the expert's segmentation of the
//! demonstration into grounded steps with their true sample ranges (`source.steps` in
//! `demo.json`). They are grading data and the built-in provider's learning data: the
//! pipeline's checks and its providers receive a [`Demo`] without them, and whoever needs
//! them (the built-in provider, the inducer, evaluation) takes them as an explicit input.

use crate::format::{Demo, StepSpan};

/// Grading data: the expert's segmentation of a demonstration, its grounded steps with their
/// sample ranges. A real robot demo usually has none.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Annotations {
    /// The annotated steps, in the file's order.
    pub steps: Vec<StepSpan>,
}

impl Annotations {
    /// Whether there are no annotated steps.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }
}

/// What a demo file holds: the demonstration and, apart, its annotations.
#[derive(Clone, Debug, PartialEq)]
pub struct DemoFile {
    /// The demonstration (what the pipeline sees).
    pub demo: Demo,
    /// Its annotated steps (grading data).
    pub annotations: Annotations,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::{Source, SourceRecord};

    #[test]
    fn the_file_form_of_source_holds_the_steps_last() {
        let source = Source {
            kind: "simulated".into(),
            generator: Some("g".into()),
            seed: Some(3),
            style: None,
        };
        let annotations =
            Annotations { steps: vec![StepSpan { step: "(grasp cap)".into(), start: 2, end: 5 }] };
        let record = SourceRecord::new(&source, &annotations);
        assert_eq!(
            serde_json::to_string(&record).unwrap_or_default(),
            r#"{"kind":"simulated","generator":"g","seed":3,"steps":[{"step":"(grasp cap)","start":2,"end":5}]}"#
        );
        assert_eq!(record.split(), (source, annotations));
        assert!(Annotations::default().is_empty());
    }
}
