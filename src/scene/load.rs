//! Loading a scene: TOML text or file, `--set section.key=value` overrides checked against the
//! table of keys, error messages that name the key and its rule, and the resolved scene back
//! as TOML.

use std::collections::BTreeSet;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::keys::{self, section_keys, section_names};
use super::types::Scene;

/// The built-in default scene (the paper's figure 2), embedded from
/// `data/scenes/figure2.toml`, which is [`keys::documented_default`]'s text. Parsing it gives
/// [`Scene::default()`].
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../data/scenes/figure2.toml");

/// Everything that can go wrong loading a scene. `Display` gives the whole
/// user-facing message.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file could not be read.
    #[error("cannot read scene file {}: {error}", path.display())]
    Io {
        /// The scene file.
        path: PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
    /// TOML syntax error, type error or unknown key in the scene text; the
    /// message (from the `toml` crate) names the key and line.
    #[error("{origin}: {message}")]
    Toml {
        /// The file name, or `<scene>` for text not read from a file.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// A command-line override is malformed, names an unknown key or gives a
    /// value of the wrong type.
    #[error("override `{spec}`: {reason}")]
    Override {
        /// The override as given.
        spec: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A value is out of its allowed range.
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// Full dotted path of the offending key, e.g. `physics.alpha`.
        field: String,
        /// The offending value, formatted.
        value: String,
        /// The allowed range or the rule broken.
        reason: String,
    },
}

pub(super) fn invalid(
    field: &str,
    value: impl fmt::Display,
    reason: impl Into<String>,
) -> SceneError {
    SceneError::Invalid {
        field: field.to_string(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// A parsed `section.key=value` override.
struct Override<'a> {
    spec: &'a str,
    section: &'a str,
    key: &'a str,
    value: toml::Value,
}

fn override_error(spec: &str, reason: impl Into<String>) -> SceneError {
    SceneError::Override {
        spec: spec.to_string(),
        reason: reason.into(),
    }
}

/// `"\n(<field> must be <rule>)"` for a known key, or for a section (`key` empty) the list of
/// its keys.
fn rule_hint(section: &str, key: &str) -> Option<String> {
    if key.is_empty() || (section.is_empty() && section_keys(key).is_some()) {
        let name = if key.is_empty() { section } else { key };
        let keys = section_keys(name)?;
        return Some(format!(
            "\n({name} must be a table [{name}] with the keys {})",
            keys.join(", ")
        ));
    }
    let k = keys::key(section, key)?;
    Some(format!("\n({} must be {})", k.field(), k.rule()))
}

/// The `(section, key)` assigned on the line holding byte `pos` of a TOML text
/// (or on the nearest line above with an `=`, for multi-line arrays); `key` is
/// empty for a table header. A heuristic for error messages only.
fn key_at(text: &str, pos: usize) -> Option<(String, String)> {
    let pos = pos.min(text.len());
    let line_no = text.get(..pos)?.matches('\n').count();
    let lines: Vec<&str> = text.lines().collect();
    let header = |l: &str| {
        let l = l.trim();
        l.starts_with('[').then(|| {
            l.trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim()
                .trim_matches('"')
                .to_string()
        })
    };
    let here = lines.get(line_no)?;
    if let Some(h) = header(here) {
        return Some((h, String::new()));
    }
    let assign = (0..=line_no)
        .rev()
        .find(|&i| header(lines[i]).is_none() && lines[i].contains('='))?;
    let section = (0..assign)
        .rev()
        .find_map(|i| header(lines[i]))
        .unwrap_or_default();
    let key = lines[assign].split('=').next()?.trim().trim_matches('"');
    match key.split_once('.') {
        Some((s, k)) if section.is_empty() => Some((s.trim().into(), k.trim().into())),
        _ => Some((section, key.to_string())),
    }
}

/// A multi-line deserialiser message joined into one line.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn parse_override(spec: &str) -> Result<Override<'_>, SceneError> {
    let Some((path, raw_value)) = spec.split_once('=') else {
        return Err(override_error(
            spec,
            "expected `section.key=value` (or `key=value` for a top-level key)",
        ));
    };
    let path = path.trim();
    let raw_value = raw_value.trim();
    let (section, key) = match path.split_once('.') {
        Some((s, k)) => (s.trim(), k.trim()),
        None => ("", path),
    };
    if key.is_empty() || key.contains('.') || (path.contains('.') && section.is_empty()) {
        return Err(override_error(
            spec,
            format!("`{path}` is not of the form `section.key` or `key`"),
        ));
    }
    let Some(keys) = section_keys(section) else {
        return Err(override_error(
            spec,
            format!(
                "unknown section `{section}` (known sections: {})",
                section_names()
            ),
        ));
    };
    if !keys.contains(&key) {
        let reason = if section.is_empty() {
            if section_keys(key).is_some() {
                format!("`{key}` is a section: use `{key}.<key>=value`")
            } else {
                format!(
                    "unknown key `{key}` (top-level keys: {}; sections: {})",
                    keys.join(", "),
                    section_names()
                )
            }
        } else {
            format!(
                "unknown key `{section}.{key}` (keys of [{section}]: {})",
                keys.join(", ")
            )
        };
        return Err(override_error(spec, reason));
    }
    // A TOML value if it parses as one, otherwise the raw text as a string.
    let value = raw_value
        .parse::<toml::Value>()
        .unwrap_or_else(|_| toml::Value::String(raw_value.to_string()));
    Ok(Override {
        spec,
        section,
        key,
        value,
    })
}

/// Applies one override to the scene table. `grid_overridden` says which of
/// `domain.cells` / `domain.dx` are set by some override: setting only one of
/// them removes the other from the table.
fn apply_override(
    table: &mut toml::Table,
    ov: &Override<'_>,
    grid_overridden: (bool, bool),
) -> Result<(), SceneError> {
    if ov.section.is_empty() {
        table.insert(ov.key.to_string(), ov.value.clone());
        return Ok(());
    }
    let entry = table
        .entry(ov.section.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let Some(section) = entry.as_table_mut() else {
        return Err(override_error(
            ov.spec,
            format!("`{}` in the scene is not a table", ov.section),
        ));
    };
    section.insert(ov.key.to_string(), ov.value.clone());
    if ov.section == "domain" {
        let (cells_set, dx_set) = grid_overridden;
        if ov.key == "cells" && !dx_set {
            section.remove("dx");
        } else if ov.key == "dx" && !cells_set {
            section.remove("cells");
        }
    }
    Ok(())
}

impl Scene {
    /// The built-in default scene, parsed from [`DEFAULT_SCENE_TOML`]
    /// (equal to [`Scene::default()`]).
    pub fn default_scene() -> Scene {
        Self::from_toml_str(DEFAULT_SCENE_TOML, &[]).unwrap_or_default()
    }

    /// Parses a scene from TOML text, applies `overrides` (`section.key=value`
    /// or `key=value`) and validates the result. A relative `deposit.profile`
    /// is taken relative to the current directory.
    pub fn from_toml_str(text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        let (mut scene, _) = Self::parse(text, "<scene>", overrides)?;
        scene.apply_physical();
        scene.clip_default_times();
        scene.validate()?;
        Ok(scene)
    }

    /// The scene stored in a run file (its `scene` attribute), with `overrides`. A file
    /// written before `regularisation.limiter_theta` existed ran the classic minmod, so a
    /// stored scene without the key reads as θ = 1, not as today's default.
    pub fn from_stored(text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        let mut table: toml::Table = match toml::from_str(text) {
            Ok(table) => table,
            Err(_) => return Scene::from_toml_str(text, overrides),
        };
        if let Some(toml::Value::Table(reg)) = table.get_mut("regularisation") {
            reg.entry("limiter_theta")
                .or_insert(toml::Value::Float(1.0));
        }
        match toml::to_string(&table) {
            Ok(text) => Scene::from_toml_str(&text, overrides),
            Err(_) => Scene::from_toml_str(text, overrides),
        }
    }

    /// The scene of a command's `[SCENE] [--set SECTION.KEY=VALUE]...`: the file, or the
    /// built-in default scene (`levee scene`) without one, with the overrides applied.
    pub fn load(path: Option<&Path>, overrides: &[String]) -> Result<Scene, SceneError> {
        match path {
            Some(path) => Scene::from_file(path, overrides),
            None => Scene::from_toml_str(super::DEFAULT_SCENE_TOML, overrides),
        }
    }

    /// Reads a scene file, applies `overrides` and validates the result. A
    /// relative `deposit.profile` given in the file is resolved against the
    /// file's directory (one given by an override stays relative to the
    /// current directory).
    pub fn from_file(path: &Path, overrides: &[String]) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|error| SceneError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        let origin = path.display().to_string();
        let (mut scene, profile_overridden) = Self::parse(&text, &origin, overrides)?;
        if !profile_overridden {
            if let Some(profile) = &scene.deposit.profile {
                if profile.is_relative() {
                    let base = path.parent().unwrap_or_else(|| Path::new(""));
                    scene.deposit.profile = Some(base.join(profile));
                }
            }
        }
        scene.apply_physical();
        scene.clip_default_times();
        scene.validate()?;
        Ok(scene)
    }

    /// Dimensional mode: replace `physics.alpha` and `physics.density_ratio` (and the deposit size given in metres, with
    /// `bed.thickness = 1`) by the values derived from `[physical]`, if present and valid.
    pub fn apply_physical(&mut self) {
        let Some(p) = &self.physical else { return };
        if p.check().is_err() || keys::check_ranges(self, Some("physical")).is_err() {
            return; // reported by validate()
        }
        let d = p.derive();
        self.physics.alpha = d.alpha;
        self.physics.density_ratio = d.density_ratio;
        self.bed.thickness = 1.0;
        if let Some(h) = p.deposit_height {
            self.deposit.height = h / d.length;
        }
        if let Some(w) = p.deposit_half_width {
            self.deposit.half_width = w / d.length;
        }
    }

    /// Output times that are the default ones (the paper's figure times, written in the
    /// default scene or left out) follow `t_end`: those after it are dropped, so
    /// `--set t_end=5000` alone works. Other given times are kept and checked by
    /// [`Scene::validate`], so a time written past `t_end` stays an error.
    fn clip_default_times(&mut self) {
        if self.output.times == super::types::Output::default().times {
            let t_end = self.t_end;
            self.output.times.retain(|&t| t <= t_end);
        }
    }

    /// Parse + overrides + deserialise, without validation. Also returns
    /// whether `deposit.profile` was set by an override.
    fn parse(text: &str, origin: &str, overrides: &[String]) -> Result<(Scene, bool), SceneError> {
        let toml_error = |e: toml::de::Error| SceneError::Toml {
            origin: origin.to_string(),
            message: format!(
                "{}{}",
                e.to_string().trim_end(),
                e.span()
                    .and_then(|span| key_at(text, span.start))
                    .and_then(|(section, key)| rule_hint(&section, &key))
                    .unwrap_or_default()
            ),
        };
        let parsed = overrides
            .iter()
            .map(|s| parse_override(s))
            .collect::<Result<Vec<_>, _>>()?;
        if parsed.is_empty() {
            // Deserialise straight from the text so errors carry line numbers.
            return toml::from_str::<Scene>(text)
                .map(|s| (s, false))
                .map_err(toml_error);
        }
        let base: toml::Table = text.parse().map_err(toml_error)?;
        let overridden: BTreeSet<(&str, &str)> =
            parsed.iter().map(|o| (o.section, o.key)).collect();
        let grid = (
            overridden.contains(&("domain", "cells")),
            overridden.contains(&("domain", "dx")),
        );
        let profile_overridden = overridden.contains(&("deposit", "profile"));

        let mut table = base.clone();
        for ov in &parsed {
            apply_override(&mut table, ov, grid)?;
        }
        match Scene::deserialize(table) {
            Ok(scene) => Ok((scene, profile_overridden)),
            Err(all_err) => {
                // Find the culprit: the file itself (reported with its line
                // numbers), or the first override after which it fails.
                toml::from_str::<Scene>(text).map_err(toml_error)?;
                let mut table = base;
                for ov in &parsed {
                    apply_override(&mut table, ov, grid)?;
                    if let Err(e) = Scene::deserialize(table.clone()) {
                        let hint = rule_hint(ov.section, ov.key).unwrap_or_default();
                        return Err(override_error(
                            ov.spec,
                            format!("{}{}", one_line(&e.to_string()), hint.replace('\n', " ")),
                        ));
                    }
                }
                // Unreachable in practice; report the combined error.
                Err(override_error(
                    &overrides.join(" "),
                    one_line(&all_err.to_string()),
                ))
            }
        }
    }

    /// The full resolved scene as TOML (every key with its value; unset
    /// optional keys are omitted). Round-trips through [`Scene::from_toml_str`].
    pub fn to_toml(&self) -> String {
        // Paths that are not UTF-8 cannot be written to TOML: write them lossily.
        let mut scene = self.clone();
        let lossy = |p: &mut Option<PathBuf>| {
            if let Some(path) = p {
                *path = PathBuf::from(path.to_string_lossy().into_owned());
            }
        };
        lossy(&mut scene.deposit.profile);
        lossy(&mut scene.output.file);
        match toml::to_string(&scene) {
            Ok(s) => s,
            Err(e) => format!("# cannot serialise scene: {e}\n"),
        }
    }
}
