//! A real vision-language model as a provider: each question becomes the stage's prompt
//! (`assets/prompts/*.md`, compiled in) with its frames attached as images, sent through any
//! [`VlmClient`] (the proxy, an OpenAI-compatible server, a replayed transcript). Predicate
//! evaluation runs the tool-call loop with the proximity and temporal tools.

use vlm::{BoxFuture, ChatRequest, ImageType, Message, Part, Role, ToolSet, VlmClient, run_tools};

use crate::baselines::nl2plan::{Known, Nl2PlanStage, Nl2PlanStep};
use crate::checks::tools;
use crate::providers::{Context, Provider, ProviderError, Reply, ToolCall};
use crate::question::{FrameRef, Question, TaskText};

const SYSTEM: &str = include_str!("../../../../assets/prompts/system.md");
const GENERATE: &str = include_str!("../../../../assets/prompts/generate.md");
const CORRECT: &str = include_str!("../../../../assets/prompts/correct.md");
const INITIAL_STATE: &str = include_str!("../../../../assets/prompts/initial_state.md");
const PLAN_SEMANTICS: &str = include_str!("../../../../assets/prompts/plan_semantics.md");
const DIRECT_PLAN: &str = include_str!("../../../../assets/prompts/direct_plan.md");
const EVALUATE_PREDICATES: &str = include_str!("../../../../assets/prompts/evaluate_predicates.md");
const NL2PLAN_TYPES: &str = include_str!("../../../../assets/prompts/nl2plan_types.md");
const NL2PLAN_HIERARCHY: &str = include_str!("../../../../assets/prompts/nl2plan_hierarchy.md");
const NL2PLAN_ACTIONS: &str = include_str!("../../../../assets/prompts/nl2plan_actions.md");
const NL2PLAN_ACTION: &str = include_str!("../../../../assets/prompts/nl2plan_action.md");
const NL2PLAN_TASK: &str = include_str!("../../../../assets/prompts/nl2plan_task.md");
const NL2PLAN_FEEDBACK: &str = include_str!("../../../../assets/prompts/nl2plan_feedback.md");

/// The most model replies one predicate evaluation may take (tool rounds included).
pub const MAX_TOOL_ROUNDS: usize = 8;

/// A VLM behind a client.
pub struct VlmProvider<C> {
    client: C,
    model: String,
    label: String,
    /// Sampling temperature (the paper's runs: the provider's default; 0 is more repeatable).
    pub temperature: Option<f64>,
}

impl<C: VlmClient> VlmProvider<C> {
    /// `model` through `client`, labelled `label` (e.g. `openai/gpt-4o via http://127.0.0.1:8080/v1`).
    pub fn new(client: C, model: impl Into<String>, label: impl Into<String>) -> VlmProvider<C> {
        VlmProvider { client, model: model.into(), label: label.into(), temperature: None }
    }
}

/// Fills `{{name}}` placeholders.
pub fn fill(template: &str, values: &[(&str, String)]) -> String {
    let mut out = template.to_string();
    for (name, value) in values {
        out = out.replace(&format!("{{{{{name}}}}}"), value);
    }
    out
}

/// The prompt text of `question` and the frames to attach, in order.
pub fn prompt(question: &Question) -> (String, Vec<FrameRef>) {
    let task_values = |t: &TaskText| {
        vec![
            ("description", t.description.clone()),
            ("actions", t.actions.join(", ")),
            ("objects", t.objects.join(", ")),
        ]
    };
    match question {
        Question::Generate { task, keyframes, previous_error } => {
            let mut v = task_values(task);
            v.push((
                "previous_error",
                previous_error.as_ref().map_or(String::new(), |e| {
                    format!("\nYour previous reply could not be used: {e}.\n")
                }),
            ));
            (fill(GENERATE, &v), keyframes.clone())
        }
        Question::DirectPlan { task, keyframes, chain_of_thought } => {
            let mut v = task_values(task);
            let reasoning = if *chain_of_thought {
                "First think step by step: what the demonstration shows, in what order, and what each action needs; then give the plan."
            } else {
                "Give only the plan."
            };
            v.push(("reasoning", reasoning.to_string()));
            (fill(DIRECT_PLAN, &v), keyframes.clone())
        }
        Question::Correct { task, check, domain, problem, feedback, frames } => {
            let mut v = task_values(task);
            v.extend([
                ("check", check.describe().to_string()),
                ("feedback", feedback.text()),
                ("domain", domain.clone()),
                ("problem", problem.clone()),
                (
                    "frames_note",
                    if frames.is_empty() {
                        String::new()
                    } else {
                        format!("The attached images show it ({}).\n", describe_frames(frames))
                    },
                ),
            ]);
            (fill(CORRECT, &v), frames.clone())
        }
        Question::InitialState { task, problem, frame } => {
            let mut v = task_values(task);
            v.push(("problem", problem.clone()));
            (fill(INITIAL_STATE, &v), vec![*frame])
        }
        Question::PlanSemantics { task, plan } => {
            let mut v = task_values(task);
            v.push((
                "plan",
                plan.iter()
                    .enumerate()
                    .map(|(k, s)| format!("{}. {s}", k + 1))
                    .collect::<Vec<_>>()
                    .join("\n"),
            ));
            (fill(PLAN_SEMANTICS, &v), Vec::new())
        }
        Question::EvaluatePredicates {
            task,
            step,
            action,
            preconditions,
            effects,
            demo,
            execution,
        } => {
            let mut v = task_values(task);
            let frame_text = |f: &FrameRef| serde_json::to_string(f).unwrap_or_default();
            v.extend([
                ("action", action.clone()),
                ("step", step.to_string()),
                ("previous_step", step.saturating_sub(1).to_string()),
                ("preconditions", list(preconditions)),
                ("effects", list(effects)),
                ("demo_before", frame_text(&demo[0])),
                ("demo_after", frame_text(&demo[1])),
                ("execution_before", frame_text(&execution[0])),
                ("execution_after", frame_text(&execution[1])),
            ]);
            (fill(EVALUATE_PREDICATES, &v), vec![demo[0], demo[1], execution[0], execution[1]])
        }
        Question::Nl2Plan { task, nl2plan, known, step } => {
            // Text only: NL2PLAN never sees a frame.
            let mut v = task_values(task);
            v.push(("known", known_text(known)));
            let template = match (step, nl2plan) {
                (Nl2PlanStep::Feedback { draft }, stage) => {
                    v.push(("what", stage.describe()));
                    v.push(("draft", draft.clone()));
                    NL2PLAN_FEEDBACK
                }
                (_, Nl2PlanStage::Types) => NL2PLAN_TYPES,
                (_, Nl2PlanStage::Hierarchy) => NL2PLAN_HIERARCHY,
                (_, Nl2PlanStage::Actions) => NL2PLAN_ACTIONS,
                (_, Nl2PlanStage::Action { action }) => {
                    v.push(("action", action.clone()));
                    NL2PLAN_ACTION
                }
                (_, Nl2PlanStage::Task) => NL2PLAN_TASK,
            };
            let revision = match step {
                Nl2PlanStep::Revise { draft, feedback } => format!(
                    "\nYour previous answer was:\n{draft}\n\nIt has these issues:\n- {}\n\nGive the corrected answer in the same contract.\n",
                    feedback.join("\n- ")
                ),
                _ => String::new(),
            };
            v.push(("revision", revision));
            (fill(template, &v), Vec::new())
        }
    }
}

/// The earlier stages' results as prompt sections.
fn known_text(known: &[Known]) -> String {
    known.iter().map(|k| format!("\n{}:\n{}\n", capitalise(&k.name), k.text)).collect()
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next().map_or(String::new(), |f| f.to_uppercase().chain(c).collect())
}

fn list(atoms: &[String]) -> String {
    if atoms.is_empty() { "(none)".into() } else { atoms.join(" ") }
}

fn describe_frames(frames: &[FrameRef]) -> String {
    frames
        .iter()
        .map(|f| serde_json::to_string(f).unwrap_or_default())
        .collect::<Vec<_>>()
        .join(", ")
}

impl<C: VlmClient> VlmProvider<C> {
    /// The client (for tests and transcripts).
    pub fn client(&self) -> &C {
        &self.client
    }

    async fn request(&self, question: &Question, context: &Context<'_>) -> ChatRequest {
        let (text, frames) = prompt(question);
        let mut parts = vec![Part::text(text)];
        for f in frames {
            match context.frames.png(f, context.execution).await {
                Some(png) => {
                    parts.push(Part::image(ImageType::sniff(&png).unwrap_or(ImageType::Png), png))
                }
                None => parts.push(Part::text(format!(
                    "(frame {} is not available)",
                    describe_frames(&[f])
                ))),
            }
        }
        let mut req = ChatRequest::new(self.model.clone());
        req.system = Some(SYSTEM.to_string());
        req.messages.push(Message::new(Role::User, parts));
        req.sampling.temperature = self.temperature;
        req
    }
}

impl<C: VlmClient> Provider for VlmProvider<C> {
    fn label(&self) -> String {
        self.label.clone()
    }

    fn ask<'a>(
        &'a self,
        question: &'a Question,
        tool_set: &'a mut dyn ToolSet,
        context: Context<'a>,
    ) -> BoxFuture<'a, Result<Reply, ProviderError>> {
        Box::pin(async move {
            let mut req = self.request(question, &context).await;
            if !matches!(question, Question::EvaluatePredicates { .. }) {
                let r = self
                    .client
                    .chat(&req)
                    .await
                    .map_err(|e| ProviderError::Model(e.to_string()))?;
                return Ok(Reply {
                    text: r.message.text(),
                    tool_calls: Vec::new(),
                    input_tokens: r.usage.input_tokens,
                    output_tokens: r.usage.output_tokens,
                });
            }
            req.tools = tools::specs();
            let conv = run_tools(&self.client, &req, tool_set, MAX_TOOL_ROUNDS)
                .await
                .map_err(|e| ProviderError::Model(e.to_string()))?;
            Ok(Reply {
                text: conv.final_text(),
                tool_calls: tool_calls(&conv.messages),
                input_tokens: conv.usage.input_tokens,
                output_tokens: conv.usage.output_tokens,
            })
        })
    }
}

/// The tool calls of a conversation with their results, in order.
fn tool_calls(messages: &[Message]) -> Vec<ToolCall> {
    let mut calls: Vec<(String, ToolCall)> = Vec::new();
    for m in messages {
        for p in &m.parts {
            match p {
                Part::ToolCall { id, name, arguments } => calls.push((
                    id.clone(),
                    ToolCall {
                        name: name.clone(),
                        arguments: arguments.clone(),
                        result: Err("no result".into()),
                    },
                )),
                Part::ToolResult { call_id, content, is_error } => {
                    if let Some((_, c)) = calls.iter_mut().find(|(id, _)| id == call_id) {
                        c.result = if *is_error {
                            Err(content
                                .as_str()
                                .map_or_else(|| content.to_string(), str::to_string))
                        } else {
                            Ok(content.clone())
                        };
                    }
                }
                _ => {}
            }
        }
    }
    calls.into_iter().map(|(_, c)| c).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task() -> TaskText {
        TaskText {
            description: "Put the cup on the shelf.".into(),
            actions: vec!["grasp".into(), "place".into()],
            objects: vec!["cup".into()],
        }
    }

    #[test]
    fn nl2plan_prompts_are_text_only_and_carry_the_loop() {
        let known = vec![Known { name: "type hierarchy".into(), text: "item - object".into() }];
        let ask = |nl2plan: Nl2PlanStage, step: Nl2PlanStep| {
            prompt(&Question::Nl2Plan { task: task(), nl2plan, known: known.clone(), step })
        };
        let (text, frames) =
            ask(Nl2PlanStage::Action { action: "place".into() }, Nl2PlanStep::Draft);
        assert!(frames.is_empty());
        assert!(text.contains("nl2plan_action, version 1"));
        assert!(text.contains("`place`") && text.contains("Type hierarchy:\nitem - object"));
        assert!(!text.contains("{{"), "every placeholder is filled: {text}");
        let (text, _) = ask(
            Nl2PlanStage::Types,
            Nl2PlanStep::Revise {
                draft: "{\"cup\": \"x\"}".into(),
                feedback: vec!["`cup` is an object, not a type".into()],
            },
        );
        assert!(text.contains("Your previous answer was:\n{\"cup\": \"x\"}"));
        assert!(text.contains("- `cup` is an object, not a type"));
        let (text, frames) =
            ask(Nl2PlanStage::Task, Nl2PlanStep::Feedback { draft: "(define (problem p))".into() });
        assert!(frames.is_empty());
        assert!(text.contains("nl2plan_feedback") && text.contains("the PDDL problem"));
        assert!(text.contains("(define (problem p))") && !text.contains("{{"));
    }
}
