//! The two channels of a results file and their JSON Schemas: one description
//! ([`RecordKind`]) that the writer sets channels up from and the reader checks channels
//! against.

use std::collections::BTreeMap;

use schemars::JsonSchema;

use super::{
    FAILURE_SCHEMA_NAME, FAILURE_TOPIC, FailureRecord, MESSAGE_ENCODING, NOMOGRAM_TOPIC,
    NomogramRecord, READS_VERSIONS, SCHEMA_ENCODING, SCHEMA_NAME, SCHEMA_VERSION,
};

/// What a channel of a results file carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordKind {
    /// [`NomogramRecord`]s on [`NOMOGRAM_TOPIC`].
    Nomogram,
    /// [`FailureRecord`]s on [`FAILURE_TOPIC`].
    Failure,
}

impl RecordKind {
    /// The channel's topic.
    #[must_use]
    pub fn topic(self) -> &'static str {
        match self {
            Self::Nomogram => NOMOGRAM_TOPIC,
            Self::Failure => FAILURE_TOPIC,
        }
    }

    /// The name of the channel's schema record.
    #[must_use]
    pub fn schema_name(self) -> &'static str {
        match self {
            Self::Nomogram => SCHEMA_NAME,
            Self::Failure => FAILURE_SCHEMA_NAME,
        }
    }

    /// How messages call one of them: `message`, `failure message`.
    #[must_use]
    pub fn message_label(self) -> &'static str {
        match self {
            Self::Nomogram => "message",
            Self::Failure => "failure message",
        }
    }

    /// The channel of a topic, if it is one of the two.
    #[must_use]
    pub fn of_topic(topic: &str) -> Option<Self> {
        [Self::Nomogram, Self::Failure]
            .into_iter()
            .find(|k| k.topic() == topic)
    }

    /// The JSON Schema of the channel's record type.
    #[must_use]
    pub fn schema(self) -> serde_json::Value {
        match self {
            Self::Nomogram => schema_of::<NomogramRecord>(),
            Self::Failure => schema_of::<FailureRecord>(),
        }
    }

    /// The channel metadata the writer stores: the schema version.
    pub(super) fn metadata() -> BTreeMap<String, String> {
        BTreeMap::from([("schema_version".to_owned(), SCHEMA_VERSION.to_string())])
    }

    /// Whether an MCAP channel carries this kind with the expected encodings: `Err` holds the
    /// message encoding and schema name found (`""` without schema).
    pub(super) fn check(self, channel: &mcap::Channel<'_>) -> Result<(), (String, String)> {
        let schema_ok = channel
            .schema
            .as_ref()
            .is_some_and(|s| s.name == self.schema_name() && s.encoding == SCHEMA_ENCODING);
        if channel.message_encoding == MESSAGE_ENCODING && schema_ok {
            Ok(())
        } else {
            Err((
                channel.message_encoding.clone(),
                channel
                    .schema
                    .as_ref()
                    .map_or_else(String::new, |s| s.name.clone()),
            ))
        }
    }
}

/// Whether this rocketgram reads records of schema version `version` ([`READS_VERSIONS`]).
#[must_use]
pub fn reads_version(version: u32) -> bool {
    READS_VERSIONS.contains(&version)
}

/// The JSON Schema of a record type: draft 2020-12 with subschemas inlined (Foxglove reads
/// schemas without `$ref`); `tests/it/results.rs` checks every field of real messages
/// against it.
fn schema_of<T: JsonSchema>() -> serde_json::Value {
    let generator = schemars::generate::SchemaSettings::draft2020_12()
        .with(|s| s.inline_subschemas = true)
        .into_generator();
    let schema = generator.into_root_schema_for::<T>();
    serde_json::to_value(schema).unwrap_or_default()
}

/// The JSON Schema of [`NomogramRecord`].
#[must_use]
pub fn record_schema() -> serde_json::Value {
    RecordKind::Nomogram.schema()
}

/// The JSON Schema of [`FailureRecord`].
#[must_use]
pub fn failure_schema() -> serde_json::Value {
    RecordKind::Failure.schema()
}
