//! The JSON record of `ir render`: the pipeline's [`RenderRecord`] with the command's name in
//! front and the comparison with a reference, if any, after it.

use radiosity::pipeline::RenderRecord;
use serde::Serialize;
use serde_json::Value;

/// The JSON record of `ir render`.
#[derive(Serialize)]
pub(super) struct CommandRecord<'a> {
    pub(super) command: &'static str,
    #[serde(flatten)]
    pub(super) render: &'a RenderRecord,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(super) compare: Option<Value>,
}
