//! The paper's baselines that are more than one question: NL2PLAN (five text-only model
//! stages with answer-criticise-revise loops, then our planner). The direct-plan baselines
//! (VLM-PLAN, with or without chain of thought) are one [`crate::Question::DirectPlan`] each,
//! read by [`crate::reply::parse_direct_plan`].

pub mod nl2plan;
