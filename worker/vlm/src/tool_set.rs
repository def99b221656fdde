//! The tools a tool loop can run: a trait, and a set of plain functions.

use serde_json::Value;

use crate::ToolSpec;
use crate::vlm_client::MaybeSend;

/// A tool implementation: JSON arguments in, a JSON result or an error message out.
#[cfg(not(target_arch = "wasm32"))]
pub type ToolFn = Box<dyn FnMut(&Value) -> Result<Value, String> + Send>;

/// A tool implementation: JSON arguments in, a JSON result or an error message out.
#[cfg(target_arch = "wasm32")]
pub type ToolFn = Box<dyn FnMut(&Value) -> Result<Value, String>>;

/// Tools by name, for [`run_tools`](crate::run_tools).
pub trait ToolSet: MaybeSend {
    /// Runs tool `name` on `arguments` (a JSON object): `None` if there is no such tool,
    /// else its result or its error message (sent to the model as an error result).
    fn call(&mut self, name: &str, arguments: &Value) -> Option<Result<Value, String>>;

    /// The names of the tools, for telling the model which exist.
    fn names(&self) -> Vec<String>;
}

/// Tools as plain functions, each with its spec (in the order added).
#[derive(Default)]
pub struct FnToolSet {
    tools: Vec<(ToolSpec, ToolFn)>,
}

impl FnToolSet {
    /// An empty set.
    pub fn new() -> FnToolSet {
        FnToolSet::default()
    }

    /// The set with one more tool (replacing one of the same name).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn with(
        mut self,
        spec: ToolSpec,
        tool: impl FnMut(&Value) -> Result<Value, String> + Send + 'static,
    ) -> FnToolSet {
        self.insert(spec, Box::new(tool));
        self
    }

    /// The set with one more tool (replacing one of the same name).
    #[cfg(target_arch = "wasm32")]
    pub fn with(
        mut self,
        spec: ToolSpec,
        tool: impl FnMut(&Value) -> Result<Value, String> + 'static,
    ) -> FnToolSet {
        self.insert(spec, Box::new(tool));
        self
    }

    /// Adds a tool (replacing one of the same name).
    pub fn insert(&mut self, spec: ToolSpec, tool: ToolFn) {
        self.tools.retain(|(s, _)| s.name != spec.name);
        self.tools.push((spec, tool));
    }

    /// The specs, for [`ChatRequest::tools`](crate::ChatRequest::tools).
    pub fn specs(&self) -> Vec<ToolSpec> {
        self.tools.iter().map(|(spec, _)| spec.clone()).collect()
    }
}

impl std::fmt::Debug for FnToolSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FnToolSet").field("names", &self.names()).finish()
    }
}

impl ToolSet for FnToolSet {
    fn call(&mut self, name: &str, arguments: &Value) -> Option<Result<Value, String>> {
        let (_, tool) = self.tools.iter_mut().find(|(spec, _)| spec.name == name)?;
        Some(tool(arguments))
    }

    fn names(&self) -> Vec<String> {
        self.tools.iter().map(|(spec, _)| spec.name.clone()).collect()
    }
}
