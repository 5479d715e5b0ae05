//! Registries of plugins by name, with "did you mean" suggestions for unknown names.

use crate::scene::params::Params;
use anyhow::{bail, Result};

/// A plugin factory: reads its parameters from a bag and builds the object.
pub type Factory<T> = fn(&mut Params) -> Result<T>;

/// One registered plugin.
pub struct Entry<T> {
    /// The name used in scenes (`type = "…"`).
    pub name: &'static str,
    /// One-line description.
    pub doc: &'static str,
    /// The factory.
    pub build: Factory<T>,
}

/// A name → factory table for one kind of plugin (BRDFs, shapes, lights, …).
pub struct Registry<T: 'static> {
    /// What the registry holds, for messages ("material", "shape", …).
    pub kind: &'static str,
    /// The plugins, in documentation order.
    pub entries: &'static [Entry<T>],
}

impl<T> Registry<T> {
    /// Looks up `name`, or fails with the nearest known names.
    pub fn get(&self, name: &str) -> Result<&Entry<T>> {
        if let Some(e) = self.entries.iter().find(|e| e.name == name) {
            return Ok(e);
        }
        let names: Vec<&str> = self.entries.iter().map(|e| e.name).collect();
        bail!(
            "unknown {} type {name:?}{}",
            self.kind,
            suggest(name, &names)
        )
    }

    /// Builds the plugin named by the bag's `type` key (or `default` when it has none).
    pub fn build(&self, p: &mut Params, default: Option<&str>) -> Result<T> {
        let name = match default {
            Some(d) => p.string_or("type", d)?,
            None => p.string("type")?,
        };
        let entry = self
            .get(&name)
            .map_err(|e| p.error_at("type", &e.to_string()))?;
        let obj = (entry.build)(p)?;
        p.finish()?;
        Ok(obj)
    }
}

/// ", did you mean \"x\" or \"y\"?" for the names within a small edit distance, or the full list.
pub fn suggest(name: &str, known: &[&str]) -> String {
    let mut scored: Vec<(f64, &str)> = known
        .iter()
        .map(|k| (strsim::jaro_winkler(name, k), *k))
        .filter(|(s, k)| *s > 0.7 || strsim::levenshtein(name, k) <= 2)
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    let near: Vec<String> = scored
        .iter()
        .take(3)
        .map(|(_, k)| format!("{k:?}"))
        .collect();
    if near.is_empty() {
        format!("; known: {}", known.join(", "))
    } else {
        format!(
            "; did you mean {}? (known: {})",
            near.join(" or "),
            known.join(", ")
        )
    }
}
