//! Lumped models: the TOML description, its validation, and what-if changes to its parameters.
//!
//! A model is a set of point masses moving vertically, joined to each other or to the ground by
//! parallel spring-damper links. One link is the cushion, whose stiffness and damping a catalogue
//! cushion replaces. A description file looks like `catalog/weerapong2021.toml`:
//!
//! ```toml
//! [model]
//! id = "my-model"
//! cushion_link = "cushion"
//!
//! [[mass]]
//! id = "seat"
//! mass_kg = 1.5
//!
//! [[link]]
//! id = "cushion"
//! from = "ground"      # the lower end: a mass id or `ground`
//! to = "seat"          # the upper end
//! stiffness_n_per_m = 95040
//! damping_n_s_per_m = 840
//! ```
//!
//! Validation names the file, line and field of every fault: unknown or duplicate ids, a
//! non-positive mass, negative stiffness or damping, a mass with no stiffness path to ground
//! (the stiffness matrix would be singular), a missing cushion link, TOML syntax errors.

pub mod occupant;
pub mod parameter;
pub mod ranges;
pub mod system;
pub mod wheel;

pub use occupant::BodyScaling;
pub use parameter::{Change, Parameter};

use crate::error::{line_of, Error, Input, InputError, Location, Result};
use serde::Deserialize;
use toml::Spanned;

/// The ground, the reserved name for the fixed end of a link.
pub const GROUND: &str = "ground";

/// The built-in models, embedded in the binary: (id, description text).
pub const BUILT_IN_MODELS: &[(&str, &str)] = &[
    (
        "weerapong2021",
        include_str!("../../catalog/weerapong2021.toml"),
    ),
    // The same model with the wheel geometry of a typical manual wheelchair (assumed, sourced in
    // the file): opt in for wheelbase delays and rolling discs.
    (
        "weerapong2021-wheels",
        include_str!("../../catalog/weerapong2021-wheels.toml"),
    ),
];

/// One end of a link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The fixed ground.
    Ground,
    /// Index into [`Model::masses`], which is also the degree of freedom.
    Mass(usize),
}

/// A point mass: one degree of freedom, vertical, positive upwards.
#[derive(Debug, Clone, PartialEq)]
pub struct Mass {
    /// The id used in parameters and outputs (`head`).
    pub id: String,
    /// A name for people (`Head`).
    pub name: String,
    /// The mass, kg.
    pub mass_kg: f64,
}

/// A parallel spring-damper between two masses or a mass and the ground.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// The id used in parameters (`front-tires`).
    pub id: String,
    /// The lower end (towards the ground).
    pub from: End,
    /// The upper end (towards the occupant's head).
    pub to: End,
    /// Stiffness, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping, N·s/m.
    pub damping_n_s_per_m: f64,
}

/// A validated model: every id unique, every link end known, every mass anchored to ground,
/// every value finite and in range. Built only by [`ModelBuilder`] (which the TOML reader uses
/// too) and changed only by methods that validate the whole result before returning it.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    id: String,
    name: String,
    source: String,
    masses: Vec<Mass>,
    links: Vec<Link>,
    cushion_link: usize,
    ground_amplitude_m: f64,
    head: Option<usize>,
    seat: Option<usize>,
    wheels: Vec<wheel::Wheel>,
    /// Indices into `masses` of the occupant's masses, ascending ([`occupant`]).
    occupant: Vec<usize>,
    /// Indices into `links` of the body's links, ascending ([`occupant`]).
    body_links: Vec<usize>,
}

/// Where in a description a fault lies, so that a reader can point at its line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// A field of the model's header (`id`, `cushion_link`, `ground_amplitude_m`, `head`, `seat`).
    Header(&'static str),
    /// A field of the i-th mass (`id`, `mass_kg`, `occupant`).
    Mass(usize, &'static str),
    /// A field of the i-th link (`id`, `from`, `to`, `stiffness_n_per_m`, `damping_n_s_per_m`,
    /// `body`).
    Link(usize, &'static str),
    /// A field of the i-th wheel (`link`, `position_m`, `radius_m`).
    Wheel(usize, &'static str),
}

impl Part {
    /// The field path as a description file spells it: `mass[2].mass_kg`.
    pub fn path(&self) -> String {
        match self {
            Part::Header(f) => format!("model.{f}"),
            Part::Mass(i, f) => format!("mass[{i}].{f}"),
            Part::Link(i, f) => format!("link[{i}].{f}"),
            Part::Wheel(i, f) => format!("wheel[{i}].{f}"),
        }
    }
}

/// A model fault before it is given a location: the error and the part at fault.
type Fault = (InputError, Part);

/// A link as described, its ends still named by id.
#[derive(Debug, Clone)]
struct LinkSpec {
    id: String,
    from: String,
    to: String,
    stiffness_n_per_m: f64,
    damping_n_s_per_m: f64,
}

/// Builds a [`Model`] piece by piece; [`ModelBuilder::build`] validates the whole.
#[derive(Debug, Clone)]
pub struct ModelBuilder {
    id: String,
    name: String,
    source: String,
    masses: Vec<Mass>,
    links: Vec<LinkSpec>,
    cushion_link: Option<String>,
    ground_amplitude_m: f64,
    head: Option<String>,
    seat: Option<String>,
    wheels: Vec<(String, f64, f64)>,
    occupant: Vec<String>,
    body_links: Vec<String>,
}

/// How to fix an id that the id check refuses.
pub const ID_HINT: &str =
    "rename it with ASCII letters, digits, `-` and `_` only (ids are typed on the command line)";

/// Checks an id's spelling: ids appear in parameters (`head.mass=6`) and output lists.
pub(crate) fn check_id(id: &str) -> std::result::Result<(), String> {
    if id.is_empty() {
        return Err("an id must not be empty".into());
    }
    if let Some(c) = id
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '-' || *c == '_'))
    {
        return Err(format!(
            "id `{id}` contains `{}`; ids may use ASCII letters, digits, `-` and `_` only",
            c.escape_default()
        ));
    }
    Ok(())
}

impl ModelBuilder {
    /// The default ground-input amplitude when a description gives none, m (the paper's Y0).
    pub const DEFAULT_GROUND_AMPLITUDE_M: f64 = 0.005;

    /// A model with this id and nothing in it yet.
    pub fn new(id: impl Into<String>) -> ModelBuilder {
        ModelBuilder {
            id: id.into(),
            name: String::new(),
            source: String::new(),
            masses: Vec::new(),
            links: Vec::new(),
            cushion_link: None,
            ground_amplitude_m: Self::DEFAULT_GROUND_AMPLITUDE_M,
            head: None,
            seat: None,
            wheels: Vec::new(),
            occupant: Vec::new(),
            body_links: Vec::new(),
        }
    }
    /// Marks the mass with this id as part of the occupant (scaled with the body mass,
    /// [`occupant`]); a mass not marked belongs to the chair.
    pub fn occupant(mut self, mass_id: impl Into<String>) -> Self {
        self.occupant.push(mass_id.into());
        self
    }
    /// Marks the link with this id as one of the body's own links (scaled with the body in
    /// proportional scaling, [`occupant`]): links inside the body and its contact with the seat.
    pub fn body_link(mut self, link_id: impl Into<String>) -> Self {
        self.body_links.push(link_id.into());
        self
    }
    /// Puts a wheel under ground link `link` at `position_m` along the chair (positive
    /// forwards) with radius `radius_m` ([`wheel`]).
    pub fn wheel(mut self, link: impl Into<String>, position_m: f64, radius_m: f64) -> Self {
        self.wheels.push((link.into(), position_m, radius_m));
        self
    }
    /// A name for people.
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }
    /// Where the values come from (a paper, a measurement).
    pub fn source(mut self, source: impl Into<String>) -> Self {
        self.source = source.into();
        self
    }
    /// Adds a mass (DOF order is the order of the calls); `name` defaults to the id.
    pub fn mass(mut self, id: impl Into<String>, name: Option<String>, mass_kg: f64) -> Self {
        let id = id.into();
        self.masses.push(Mass {
            name: name.unwrap_or_else(|| id.clone()),
            id,
            mass_kg,
        });
        self
    }
    /// Adds a link from `from` (the lower end, a mass id or `ground`) to `to`.
    pub fn link(
        mut self,
        id: impl Into<String>,
        from: impl Into<String>,
        to: impl Into<String>,
        stiffness_n_per_m: f64,
        damping_n_s_per_m: f64,
    ) -> Self {
        self.links.push(LinkSpec {
            id: id.into(),
            from: from.into(),
            to: to.into(),
            stiffness_n_per_m,
            damping_n_s_per_m,
        });
        self
    }
    /// Names the link the cushion occupies.
    pub fn cushion_link(mut self, id: impl Into<String>) -> Self {
        self.cushion_link = Some(id.into());
        self
    }
    /// The ground-input amplitude of the model's source, m.
    pub fn ground_amplitude_m(mut self, amplitude_m: f64) -> Self {
        self.ground_amplitude_m = amplitude_m;
        self
    }
    /// Names the mass the head objectives look at (default: a mass with id `head`).
    pub fn head(mut self, mass_id: impl Into<String>) -> Self {
        self.head = Some(mass_id.into());
        self
    }
    /// Names the mass the seat objectives look at (default: the cushion link's upper end).
    pub fn seat(mut self, mass_id: impl Into<String>) -> Self {
        self.seat = Some(mass_id.into());
        self
    }

    /// Validates the description and returns the model; errors name the field at fault in
    /// the model called `id`.
    pub fn build(self) -> Result<Model> {
        let source = format!("model {}", self.id);
        self.build_located()
            .map_err(|(e, part)| e.at(Location::new(source).field(part.path())).into())
    }

    /// Validates the description; a fault comes with the part it lies in. (The error is large
    /// but built at most once per description, on the cold path.)
    #[allow(clippy::result_large_err)]
    fn build_located(self) -> std::result::Result<Model, Fault> {
        check_id(&self.id).map_err(|m| (InputError::new(m).hint(ID_HINT), Part::Header("id")))?;
        if self.masses.is_empty() {
            return Err((
                InputError::new("the model has no masses")
                    .hint("add at least one [[mass]] table with `id` and `mass_kg`"),
                Part::Header("id"),
            ));
        }
        let mut seen: Vec<&str> = Vec::new();
        for (i, m) in self.masses.iter().enumerate() {
            claim_id(&seen, &m.id, Part::Mass(i, "id"))?;
            seen.push(&m.id);
            check_mass(&m.id, m.mass_kg).map_err(|e| (e, Part::Mass(i, "mass_kg")))?;
        }
        let links = self.resolved_links(&mut seen)?;
        let cushion_link = self.named_cushion_link(&links)?;
        let a = self.ground_amplitude_m;
        if !(a.is_finite() && a > 0.0) {
            return Err((
                InputError::new(format!("ground_amplitude_m = {a}; it must be positive"))
                    .hint("give the ground input amplitude in metres, for example 0.005"),
                Part::Header("ground_amplitude_m"),
            ));
        }
        let head = self
            .named_dof(&self.head, "head")?
            .or_else(|| self.masses.iter().position(|m| m.id == "head"));
        let seat = self.named_dof(&self.seat, "seat")?;
        let wheels = self.resolved_wheels(&links)?;
        let (occupant, body_links) = occupant::resolve_marks(
            &self.masses,
            &links,
            cushion_link,
            &self.occupant,
            &self.body_links,
        )?;
        let model = Model {
            occupant,
            body_links,
            wheels,
            id: self.id,
            name: self.name,
            source: self.source,
            masses: self.masses,
            links,
            cushion_link,
            ground_amplitude_m: a,
            head,
            seat,
        };
        ranges::check_model(&model)?;
        if let Some(i) = model.first_unanchored_mass() {
            return Err((
                InputError::new(format!(
                    "mass `{}` has no path of stiff links to ground, so the stiffness matrix would be singular",
                    model.masses[i].id
                ))
                .hint("join it to the rest of the model or to `ground` by a link with positive stiffness"),
                Part::Mass(i, "id"),
            ));
        }
        Ok(model)
    }

    /// The links with their ends resolved to masses or the ground, each id claimed in `seen`
    /// (after the masses') and each end and value checked.
    #[allow(clippy::result_large_err)]
    fn resolved_links<'a>(
        &'a self,
        seen: &mut Vec<&'a str>,
    ) -> std::result::Result<Vec<Link>, Fault> {
        let mut links = Vec::with_capacity(self.links.len());
        for (i, l) in self.links.iter().enumerate() {
            claim_id(seen, &l.id, Part::Link(i, "id"))?;
            seen.push(&l.id);
            let from = self.link_end(&l.from, Part::Link(i, "from"))?;
            let to = self.link_end(&l.to, Part::Link(i, "to"))?;
            if from == to {
                return Err((
                    InputError::new(format!("link `{}` joins `{}` to itself", l.id, l.from))
                        .hint("a link joins two different masses, or a mass and `ground`"),
                    Part::Link(i, "to"),
                ));
            }
            check_link_value(&l.id, "stiffness_n_per_m", l.stiffness_n_per_m)
                .map_err(|e| (e, Part::Link(i, "stiffness_n_per_m")))?;
            check_link_value(&l.id, "damping_n_s_per_m", l.damping_n_s_per_m)
                .map_err(|e| (e, Part::Link(i, "damping_n_s_per_m")))?;
            links.push(Link {
                id: l.id.clone(),
                from,
                to,
                stiffness_n_per_m: l.stiffness_n_per_m,
                damping_n_s_per_m: l.damping_n_s_per_m,
            });
        }
        Ok(links)
    }

    /// The end a link names: `ground`, or the mass with that id.
    #[allow(clippy::result_large_err)]
    fn link_end(&self, name: &str, part: Part) -> std::result::Result<End, Fault> {
        if name == GROUND {
            return Ok(End::Ground);
        }
        self.masses
            .iter()
            .position(|m| m.id == name)
            .map(End::Mass)
            .ok_or_else(|| {
                (
                    InputError::new(format!("link end `{name}` is not a mass")).hint(format!(
                        "use `ground` or one of the masses: {}",
                        crate::error::shortlist(name, self.masses.iter().map(|m| m.id.as_str()))
                    )),
                    part,
                )
            })
    }

    /// The index among `links` of the link the cushion occupies, which the model must name.
    #[allow(clippy::result_large_err)]
    fn named_cushion_link(&self, links: &[Link]) -> std::result::Result<usize, Fault> {
        let Some(name) = &self.cushion_link else {
            return Err((
                InputError::new("the model names no cushion link").hint(
                    "add `cushion_link = \"LINK-ID\"` to [model], naming the link the cushion occupies",
                ),
                Part::Header("cushion_link"),
            ));
        };
        links.iter().position(|l| &l.id == name).ok_or_else(|| {
            (
                InputError::new(format!("cushion_link `{name}` is not a link")).hint(format!(
                    "name one of the links: {}",
                    crate::error::shortlist(name, links.iter().map(|l| l.id.as_str()))
                )),
                Part::Header("cushion_link"),
            )
        })
    }

    /// The degree of freedom of the mass named for `field` (`head`, `seat`), when one is named.
    #[allow(clippy::result_large_err)]
    fn named_dof(
        &self,
        name: &Option<String>,
        field: &'static str,
    ) -> std::result::Result<Option<usize>, Fault> {
        match name {
            None => Ok(None),
            Some(n) => self
                .masses
                .iter()
                .position(|m| &m.id == n)
                .map(Some)
                .ok_or_else(|| {
                    (
                        InputError::new(format!("{field} `{n}` is not a mass")).hint(format!(
                            "name one of the masses: {}",
                            crate::error::shortlist(n, self.masses.iter().map(|m| m.id.as_str()))
                        )),
                        Part::Header(field),
                    )
                }),
        }
    }

    /// The wheels, each under a ground link of `links` of its own, with its position and
    /// radius checked.
    #[allow(clippy::result_large_err)]
    fn resolved_wheels(&self, links: &[Link]) -> std::result::Result<Vec<wheel::Wheel>, Fault> {
        let mut wheels: Vec<wheel::Wheel> = Vec::with_capacity(self.wheels.len());
        for (i, (name, position, radius)) in self.wheels.iter().enumerate() {
            let grounded: Vec<&str> = links
                .iter()
                .filter(|l| l.from == End::Ground || l.to == End::Ground)
                .map(|l| l.id.as_str())
                .collect();
            let fix = format!(
                "name a link with one end on `ground`: {}",
                crate::error::shortlist(name, grounded.iter().copied())
            );
            let index = links.iter().position(|l| &l.id == name).ok_or_else(|| {
                (
                    InputError::new(format!("wheel link `{name}` is not a link")).hint(fix.clone()),
                    Part::Wheel(i, "link"),
                )
            })?;
            let l = &links[index];
            if l.from != End::Ground && l.to != End::Ground {
                return Err((
                    InputError::new(format!(
                        "wheel link `{name}` is not a ground link (it joins two masses), so no wheel can roll under it"
                    ))
                    .hint(fix),
                    Part::Wheel(i, "link"),
                ));
            }
            if wheels.iter().any(|o| o.link == index) {
                return Err((
                    InputError::new(format!("link `{name}` has two wheels"))
                        .hint("give each ground link at most one [[wheel]] table"),
                    Part::Wheel(i, "link"),
                ));
            }
            wheel::check_position(name, *position)
                .map_err(|e| (e, Part::Wheel(i, "position_m")))?;
            wheel::check_radius(name, *radius).map_err(|e| (e, Part::Wheel(i, "radius_m")))?;
            wheels.push(wheel::Wheel {
                link: index,
                position_m: *position,
                radius_m: *radius,
            });
        }
        Ok(wheels)
    }
}

/// Refuses a mass or link id that is not an id, is `ground`, or is already among `seen`.
#[allow(clippy::result_large_err)]
fn claim_id(seen: &[&str], id: &str, part: Part) -> std::result::Result<(), Fault> {
    check_id(id).map_err(|m| (InputError::new(m).hint(ID_HINT), part))?;
    if id == GROUND {
        return Err((
            InputError::new("`ground` is reserved for the fixed end of a link")
                .hint("choose another id"),
            part,
        ));
    }
    if seen.contains(&id) {
        return Err((
            InputError::new(format!("duplicate id `{id}`"))
                .hint("every mass and link needs an id of its own"),
            part,
        ));
    }
    Ok(())
}

/// A mass must be positive and finite.
fn check_mass(id: &str, kg: f64) -> std::result::Result<(), InputError> {
    if kg.is_finite() && kg > 0.0 {
        Ok(())
    } else {
        Err(InputError::new(format!(
            "mass `{id}` has mass_kg = {kg}; a mass must be positive and finite"
        ))
        .hint("give the mass in kilograms, for example mass_kg = 5.5"))
    }
}

/// A link's stiffness or damping must be zero or positive and finite.
fn check_link_value(id: &str, field: &str, value: f64) -> std::result::Result<(), InputError> {
    if value.is_finite() && value >= 0.0 {
        return Ok(());
    }
    let unit = if field.starts_with("stiffness") {
        "N/m"
    } else {
        "N*s/m"
    };
    Err(InputError::new(format!(
        "link `{id}` has {field} = {value}; it must be zero or positive and finite"
    ))
    .hint(format!("give it in {unit}")))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    model: RawHeader,
    #[serde(default)]
    mass: Vec<RawMass>,
    #[serde(default)]
    link: Vec<RawLink>,
    #[serde(default)]
    wheel: Vec<RawWheel>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWheel {
    link: Spanned<String>,
    position_m: Spanned<f64>,
    radius_m: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHeader {
    id: Spanned<String>,
    name: Option<String>,
    source: Option<String>,
    cushion_link: Option<Spanned<String>>,
    ground_amplitude_m: Option<Spanned<f64>>,
    head: Option<Spanned<String>>,
    seat: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMass {
    id: Spanned<String>,
    name: Option<String>,
    mass_kg: Spanned<f64>,
    occupant: Option<Spanned<bool>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLink {
    id: Spanned<String>,
    from: Spanned<String>,
    to: Spanned<String>,
    stiffness_n_per_m: Spanned<f64>,
    damping_n_s_per_m: Spanned<f64>,
    body: Option<Spanned<bool>>,
}

impl RawFile {
    /// The byte span of a part of the description, for its line number.
    fn span(&self, part: Part) -> std::ops::Range<usize> {
        let h = &self.model;
        match part {
            Part::Header("cushion_link") => h.cushion_link.as_ref().map(|s| s.span()),
            Part::Header("ground_amplitude_m") => h.ground_amplitude_m.as_ref().map(|s| s.span()),
            Part::Header("head") => h.head.as_ref().map(|s| s.span()),
            Part::Header("seat") => h.seat.as_ref().map(|s| s.span()),
            Part::Header(_) => None,
            Part::Mass(i, "mass_kg") => Some(self.mass[i].mass_kg.span()),
            Part::Mass(i, "occupant") => self.mass[i]
                .occupant
                .as_ref()
                .map(|s| s.span())
                .or_else(|| Some(self.mass[i].id.span())),
            Part::Mass(i, _) => Some(self.mass[i].id.span()),
            Part::Link(i, "from") => Some(self.link[i].from.span()),
            Part::Link(i, "to") => Some(self.link[i].to.span()),
            Part::Link(i, "stiffness_n_per_m") => Some(self.link[i].stiffness_n_per_m.span()),
            Part::Link(i, "damping_n_s_per_m") => Some(self.link[i].damping_n_s_per_m.span()),
            Part::Link(i, "body") => self.link[i]
                .body
                .as_ref()
                .map(|s| s.span())
                .or_else(|| Some(self.link[i].id.span())),
            Part::Link(i, _) => Some(self.link[i].id.span()),
            Part::Wheel(i, "position_m") => Some(self.wheel[i].position_m.span()),
            Part::Wheel(i, "radius_m") => Some(self.wheel[i].radius_m.span()),
            Part::Wheel(i, _) => Some(self.wheel[i].link.span()),
        }
        .unwrap_or_else(|| h.id.span())
    }
}

/// Maps a TOML parse error to an input error at its line.
pub(crate) fn toml_error(e: &toml::de::Error, text: &str, source: &str, hint: &str) -> Error {
    let mut loc = Location::new(source);
    if let Some(span) = e.span() {
        loc = loc.line(line_of(text, span.start));
    }
    Error::Input(
        InputError::new(e.message().trim().to_string())
            .at(loc)
            .hint(hint),
    )
}

impl Model {
    /// Looks a built-in model up by id.
    pub fn built_in(id: &str) -> Option<Model> {
        BUILT_IN_MODELS
            .iter()
            .find(|(name, _)| *name == id)
            .map(|(name, text)| {
                Model::from_toml_str(text, &format!("built-in model {name}"))
                    .expect("built-in models are valid (tested)")
            })
    }

    /// The description text of a built-in model, as shipped in catalog/.
    pub fn built_in_text(id: &str) -> Option<&'static str> {
        BUILT_IN_MODELS
            .iter()
            .find(|(name, _)| *name == id)
            .map(|(_, text)| *text)
    }

    /// Parses and validates a model description; `source` names it in error messages, which
    /// give the line and field of every fault.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Model> {
        ranges::check_integer_literals(text, source)?;
        let raw: RawFile = toml::from_str(text).map_err(|e| {
            toml_error(
                &e,
                text,
                source,
                "see catalog/weerapong2021.toml, the built-in model weerapong2021, for the format",
            )
        })?;
        let h = &raw.model;
        let mut b = ModelBuilder::new(h.id.get_ref().clone())
            .name(h.name.clone().unwrap_or_default())
            .source(h.source.clone().unwrap_or_default());
        if let Some(c) = &h.cushion_link {
            b = b.cushion_link(c.get_ref().clone());
        }
        if let Some(a) = &h.ground_amplitude_m {
            b = b.ground_amplitude_m(*a.get_ref());
        }
        if let Some(m) = &h.head {
            b = b.head(m.get_ref().clone());
        }
        if let Some(m) = &h.seat {
            b = b.seat(m.get_ref().clone());
        }
        for m in &raw.mass {
            b = b.mass(m.id.get_ref().clone(), m.name.clone(), *m.mass_kg.get_ref());
            if m.occupant.as_ref().is_some_and(|o| *o.get_ref()) {
                b = b.occupant(m.id.get_ref().clone());
            }
        }
        for l in &raw.link {
            b = b.link(
                l.id.get_ref().clone(),
                l.from.get_ref().clone(),
                l.to.get_ref().clone(),
                *l.stiffness_n_per_m.get_ref(),
                *l.damping_n_s_per_m.get_ref(),
            );
            if l.body.as_ref().is_some_and(|o| *o.get_ref()) {
                b = b.body_link(l.id.get_ref().clone());
            }
        }
        for w in &raw.wheel {
            b = b.wheel(
                w.link.get_ref().clone(),
                *w.position_m.get_ref(),
                *w.radius_m.get_ref(),
            );
        }
        b.build_located().map_err(|(e, part)| {
            let line = line_of(text, raw.span(part).start);
            let mut loc = Location::new(source).line(line);
            if part != Part::Header("id") || !raw.mass.is_empty() {
                loc = loc.field(part.path());
            }
            e.at(loc).into()
        })
    }

    /// The model's id.
    pub fn id(&self) -> &str {
        &self.id
    }
    /// A name for people (may be empty).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Where the values come from (may be empty).
    pub fn source(&self) -> &str {
        &self.source
    }
    /// The masses, in DOF order.
    pub fn masses(&self) -> &[Mass] {
        &self.masses
    }
    /// The links, in the description's order.
    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// Index into [`Model::links`] of the cushion.
    pub fn cushion_link_index(&self) -> usize {
        self.cushion_link
    }
    /// The ground-input amplitude the model's source uses, m.
    pub fn ground_amplitude_m(&self) -> f64 {
        self.ground_amplitude_m
    }
    /// The DOF the head objectives look at: the mass the description names `head`, or a mass
    /// whose id is `head`.
    pub fn head_dof(&self) -> Option<usize> {
        self.head
    }
    /// The DOF the seat objectives look at: the mass the description names `seat`, else the
    /// mass the cushion carries (the cushion link's upper end).
    pub fn seat_dof(&self) -> Option<usize> {
        self.seat.or(match self.cushion().to {
            End::Mass(i) => Some(i),
            End::Ground => None,
        })
    }

    /// The wheels ([`wheel`]): empty for a model without wheels, whose ground links all see the
    /// same point input (the paper).
    pub fn wheels(&self) -> &[wheel::Wheel] {
        &self.wheels
    }

    /// The wheel on link `link` (an index into [`Model::links`]), if the model describes one.
    pub fn wheel_of_link(&self, link: usize) -> Option<&wheel::Wheel> {
        self.wheels.iter().find(|w| w.link == link)
    }

    /// The position of the leading wheel along the chair (m); 0 without wheels. Ground links
    /// without a wheel in a model with wheels are point contacts at position 0.
    pub fn lead_position_m(&self) -> f64 {
        if self.wheels.is_empty() {
            return 0.0;
        }
        let unwheeled = self.links.iter().enumerate().any(|(i, l)| {
            (l.from == End::Ground || l.to == End::Ground) && self.wheel_of_link(i).is_none()
        });
        let lead = self
            .wheels
            .iter()
            .map(|w| w.position_m)
            .fold(f64::NEG_INFINITY, f64::max);
        if unwheeled {
            lead.max(0.0)
        } else {
            lead
        }
    }

    /// The same model with point contacts in place of its wheels (radius 0, positions kept):
    /// the wheelbase delay without the discs' enveloping.
    pub fn with_point_contacts(&self) -> Model {
        let mut out = self.clone();
        for w in &mut out.wheels {
            w.radius_m = 0.0;
        }
        out
    }

    /// Index of the mass with this id.
    pub fn mass_index(&self, id: &str) -> Option<usize> {
        self.masses.iter().position(|m| m.id == id)
    }

    /// Index of the link with this id; `cushion` also names the cushion link.
    pub fn link_index(&self, id: &str) -> Option<usize> {
        self.links
            .iter()
            .position(|l| l.id == id)
            .or_else(|| (id == "cushion").then_some(self.cushion_link))
    }

    /// The mass ids, in DOF order.
    pub fn dof_ids(&self) -> Vec<&str> {
        self.masses.iter().map(|m| m.id.as_str()).collect()
    }

    /// The cushion link.
    pub fn cushion(&self) -> &Link {
        &self.links[self.cushion_link]
    }

    /// The same model with a cushion of this stiffness and damping in the cushion link.
    pub fn with_cushion(&self, stiffness_n_per_m: f64, damping_n_s_per_m: f64) -> Result<Model> {
        let id = self.cushion().id.clone();
        self.with_changes(&[
            Change::new(Parameter::Stiffness(id.clone()), stiffness_n_per_m),
            Change::new(Parameter::Damping(id), damping_n_s_per_m),
        ])
    }

    /// The same model with these parameter changes, applied in order and validated as a whole:
    /// either every change applies and the result is a valid model, or the model is unchanged
    /// and the error names the first change at fault.
    pub fn with_changes(&self, changes: &[Change]) -> Result<Model> {
        let mut out = self.clone();
        for change in changes {
            let fault = |e: InputError| -> Error {
                e.at(Location::given(Input::Set, change.to_string())).into()
            };
            match &change.parameter {
                Parameter::Mass(id) => {
                    let i = out
                        .mass_index(id)
                        .ok_or_else(|| fault(out.not_a(id, "mass")))?;
                    check_mass(id, change.value).map_err(fault)?;
                    out.masses[i].mass_kg = change.value;
                }
                Parameter::Stiffness(id) | Parameter::Damping(id) => {
                    let i = out
                        .link_index(id)
                        .ok_or_else(|| fault(out.not_a(id, "link")))?;
                    let field = change.parameter.field();
                    check_link_value(id, field, change.value).map_err(fault)?;
                    let link = &mut out.links[i];
                    if matches!(change.parameter, Parameter::Stiffness(_)) {
                        link.stiffness_n_per_m = change.value;
                        if let Some(m) = out.first_unanchored_mass() {
                            return Err(fault(
                                InputError::new(format!(
                                    "with this value mass `{}` has no stiff path to ground (singular stiffness matrix)",
                                    out.masses[m].id
                                ))
                                .hint("keep a positive stiffness on at least one path from every mass to ground"),
                            ));
                        }
                    } else {
                        link.damping_n_s_per_m = change.value;
                    }
                }
                Parameter::WheelRadius(id) | Parameter::WheelPosition(id) => {
                    let w = out
                        .link_index(id)
                        .and_then(|i| out.wheels.iter().position(|w| w.link == i))
                        .ok_or_else(|| fault(out.not_a(id, "link with a wheel")))?;
                    if matches!(change.parameter, Parameter::WheelRadius(_)) {
                        wheel::check_radius(id, change.value).map_err(fault)?;
                        out.wheels[w].radius_m = change.value;
                    } else {
                        wheel::check_position(id, change.value).map_err(fault)?;
                        out.wheels[w].position_m = change.value;
                    }
                }
            }
            ranges::check_model(&out).map_err(|(e, _)| fault(e))?;
        }
        Ok(out)
    }

    fn not_a(&self, id: &str, what: &str) -> InputError {
        InputError::new(format!("`{id}` is not a {what} of model {}", self.id))
            .hint(Parameter::targets_hint(self))
    }

    /// The first mass (in DOF order) with no path to ground through links of positive stiffness.
    pub fn first_unanchored_mass(&self) -> Option<usize> {
        // Union-find over masses plus a ground node at index n.
        let n = self.masses.len();
        let mut parent: Vec<usize> = (0..=n).collect();
        fn find(p: &mut [usize], mut x: usize) -> usize {
            while p[x] != x {
                p[x] = p[p[x]];
                x = p[x];
            }
            x
        }
        let node = |e: End| match e {
            End::Ground => n,
            End::Mass(i) => i,
        };
        for l in self.links.iter().filter(|l| l.stiffness_n_per_m > 0.0) {
            let (a, b) = (
                find(&mut parent, node(l.from)),
                find(&mut parent, node(l.to)),
            );
            parent[a] = b;
        }
        let ground = find(&mut parent, n);
        (0..n).find(|&i| find(&mut parent, i) != ground)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_dof() -> ModelBuilder {
        ModelBuilder::new("t")
            .mass("a", None, 2.0)
            .mass("b", None, 1.0)
            .link("ground-a", "ground", "a", 1000.0, 10.0)
            .link("cushion", "a", "b", 500.0, 5.0)
            .cushion_link("cushion")
    }

    #[test]
    fn builder_validates_like_the_reader() {
        let m = two_dof().build().unwrap();
        assert_eq!(m.dof_ids(), ["a", "b"]);
        assert_eq!(m.seat_dof(), Some(1));
        assert_eq!(m.head_dof(), None);
        let e = two_dof().mass("c", None, f64::NAN).build().unwrap_err();
        assert!(e.to_string().contains("mass[2].mass_kg"), "{e}");
        let e = two_dof()
            .link("loose", "b", "ground", -1.0, 0.0)
            .build()
            .unwrap_err();
        assert!(e.to_string().contains("link[2].stiffness_n_per_m"), "{e}");
        let e = two_dof().head("nobody").build().unwrap_err();
        assert!(e.to_string().contains("model.head"), "{e}");
    }

    #[test]
    fn changes_are_all_or_nothing() {
        let m = two_dof().build().unwrap();
        // A grounding link set to zero stiffness leaves `a` and `b` without a path to ground.
        let bad = [Change::new(Parameter::Stiffness("ground-a".into()), 0.0)];
        assert!(m.with_changes(&bad).is_err());
        assert_eq!(
            m.links()[0].stiffness_n_per_m,
            1000.0,
            "unchanged after a failure"
        );
        for bad in [f64::NAN, -1.0, f64::INFINITY] {
            assert!(m.with_cushion(bad, 1.0).is_err());
            assert!(m.with_cushion(1.0, bad).is_err());
        }
        let ok = m.with_cushion(700.0, 7.0).unwrap();
        assert_eq!(ok.cushion().stiffness_n_per_m, 700.0);
        assert_eq!(ok.cushion().damping_n_s_per_m, 7.0);
    }
}
