//! From a spec to runs: the grid variants x datasets x seeds, expanded into stages
//! (dataset -> predictor -> critic; dataset -> baseline), each a run identified by the hash
//! of its resolved config. A stage shared by several variants is one run.

use super::parser::{Parser, SpecError};
use super::spec::{DatasetSource, SweepSpec};
use crate::data::generate::GenerateSpec;
use crate::eval::EvalConfig;
use crate::models::{PredictorConfig, StateKind, TrunkConfig};
use crate::rundir::config::{
    CriticRun, DatasetRun, ForwardConsistencyRun, PredictorRun, ReferenceRun, TrunkRun, SIMULATOR,
};
use crate::rundir::{Kind, KindConfig, Plan, PlannedRun, RunConfig};
use crate::sim::Preset;
use crate::train::TrainConfig;
use std::collections::{HashMap, HashSet};
use std::path::PathBuf;

struct Builder {
    runs: Vec<PlannedRun>,
    index: HashMap<String, usize>,
    /// Predictor runs by their config without the name: critics that give their predictor
    /// the same settings of their own share one run (named after the first of them).
    predictors: HashMap<String, String>,
}

impl Builder {
    /// Adds a run (or notes another variant on an existing one); returns its id.
    fn add(&mut self, cfg: RunConfig, variant: &str, deps: Vec<String>) -> String {
        let id = cfg.id();
        if let Some(&i) = self.index.get(&id) {
            self.note_variant(i, variant);
            return id;
        }
        self.index.insert(id.clone(), self.runs.len());
        self.runs.push(PlannedRun {
            id: id.clone(),
            name: cfg.name.clone(),
            kind: cfg.kind(),
            variants: vec![variant.to_string()],
            dataset: cfg.dataset_name.clone(),
            seed: cfg.seed,
            deps,
            config: Some(cfg),
        });
        id
    }

    /// Records that `variant` uses run `i`.
    fn note_variant(&mut self, i: usize, variant: &str) {
        if !self.runs[i].variants.iter().any(|v| v == variant) {
            self.runs[i].variants.push(variant.to_string());
        }
    }

    /// Adds a predictor run unless one with the same settings under another name exists.
    fn add_predictor(&mut self, cfg: RunConfig, variant: &str, deps: Vec<String>) -> String {
        let unnamed = RunConfig { name: String::new(), ..cfg.clone() }.id();
        if let Some(id) = self.predictors.get(&unnamed).cloned() {
            self.note_variant(self.index[&id], variant);
            return id;
        }
        let id = self.add(cfg, variant, deps);
        self.predictors.insert(unnamed, id.clone());
        id
    }
}

/// Resolves the whole grid; every value error is reported with its position in the spec.
pub fn resolve_all(spec: &SweepSpec, p: &Parser) -> Result<Vec<PlannedRun>, SpecError> {
    let mut b = Builder { runs: Vec::new(), index: HashMap::new(), predictors: HashMap::new() };
    let empty = toml::Table::new();
    let d = |k: &str| spec.defaults.get(k).unwrap_or(&empty);
    for ds in &spec.datasets {
        // The dataset stage (generated) or the folder (imported), and its preset.
        let (dataset_id, dataset_ref, preset) = match &ds.source {
            DatasetSource::Generate { preset, per_class, test_per_class, seed, distractor, expert } => {
                let generate = GenerateSpec {
                    preset: *preset,
                    seed: *seed,
                    per_class: *per_class,
                    test_per_class: *test_per_class,
                    distractor: *distractor,
                    expert: *expert,
                };
                let c = RunConfig::new(
                    format!("{}/dataset", ds.name),
                    *seed,
                    &ds.name,
                    Kind::Dataset.name(),
                    KindConfig::Dataset(DatasetRun { generate }),
                );
                let id = b.add(c, "dataset", vec![]);
                (Some(id.clone()), PathBuf::from(format!("../{id}/{}", crate::rundir::DATASET)), *preset)
            }
            DatasetSource::Path(path) => {
                let m = crate::data::format::Manifest::read(path)
                    .map_err(|e| p.err(&["datasets", &ds.name, "path"], format!("{e:#}")))?;
                let preset = Preset::parse(&m.preset).ok_or_else(|| {
                    p.err(
                        &["datasets", &ds.name, "path"],
                        format!("dataset preset `{}` is neither lab nor sim", m.preset),
                    )
                })?;
                let abs = std::fs::canonicalize(path).unwrap_or(path.clone());
                (None, abs, preset)
            }
        };
        let ds_deps: Vec<String> = dataset_id.iter().cloned().collect();
        for v in &spec.variants {
            if v.datasets.as_ref().is_some_and(|only| !only.contains(&ds.name)) {
                continue;
            }
            let vp = |k: &'static str| vec!["variants", v.name.as_str(), k];
            let eval: EvalConfig = p.resolve_with(
                &EvalConfig::paper(preset),
                &[(d("eval"), vec!["defaults", "eval"]), (&v.eval, vp("eval"))],
                EvalConfig::OPTIONAL_KEYS,
            )?;
            if !eval.protocols.contains(&crate::sim::TrialProtocol::Standard) {
                let at = if v.eval.contains_key("protocols") { vp("eval") } else { vec!["defaults", "eval"] };
                return Err(p.err(
                    &[at.as_slice(), &["protocols"]].concat(),
                    "`protocols` must include \"standard\" (the paper's placements, which every table reads); \
                     add \"hard\" beside it, e.g. protocols = [\"standard\", \"hard\"]",
                ));
            }
            let trunk = || -> Result<TrunkConfig, SpecError> {
                p.resolve(&TrunkConfig::default(), &[(d("trunk"), vec!["defaults", "trunk"]), (&v.trunk, vp("trunk"))])
            };
            let train = || {
                let optional: &[&str] =
                    if v.kind == Kind::Critic { TrainConfig::CRITIC_OPTIONAL_KEYS } else { TrainConfig::OPTIONAL_KEYS };
                p.resolve_with(
                    &crate::kinds::train_defaults(v.kind, preset),
                    &[(d("train"), vec!["defaults", "train"]), (&v.train, vp("train"))],
                    optional,
                )
            };
            for &seed in &spec.seeds {
                let name = format!("{}/{}/seed{seed}", ds.name, v.name);
                let dataset = dataset_ref.clone();
                let mut deps = ds_deps.clone();
                let (model, body) = match v.kind {
                    Kind::Critic if v.predictor.get("arch").and_then(|a| a.as_str()) == Some(SIMULATOR) => {
                        // True futures: the simulator renders them, nothing to train.
                        if let Some(k) = v.predictor.keys().find(|k| *k != "arch") {
                            return Err(p.err(
                                &["variants", &v.name, "predictor", k],
                                "the simulator predictor takes no other keys (it renders true futures)",
                            ));
                        }
                        if let Some(k) = v.predictor_train.keys().next() {
                            return Err(p.err(
                                &["variants", &v.name, "predictor_train", k],
                                "the simulator predictor is not trained; remove predictor_train",
                            ));
                        }
                        let critic = CriticRun {
                            dataset,
                            predictor_run: None,
                            trunk: trunk()?,
                            train: train()?,
                            eval: eval.clone(),
                        };
                        (SIMULATOR.to_string(), KindConfig::Critic(critic))
                    }
                    Kind::Predictor if v.predictor.get("arch").and_then(|a| a.as_str()) == Some(SIMULATOR) => {
                        return Err(p.err(
                            &["variants", &v.name, "predictor", "arch"],
                            "the simulator renders true futures and is not trained: use it in a critic variant",
                        ));
                    }
                    Kind::Critic | Kind::Predictor => {
                        let pc: PredictorConfig = p.resolve_with(
                            &PredictorConfig::default(),
                            &[(d("predictor"), vec!["defaults", "predictor"]), (&v.predictor, vp("predictor"))],
                            PredictorConfig::OPTIONAL_KEYS,
                        )?;
                        if let Err((key, why)) = pc.check() {
                            return Err(p.err(&["variants", &v.name, "predictor", key], why));
                        }
                        let (train_table, train_path) = if v.kind == Kind::Critic {
                            (&v.predictor_train, vp("predictor_train"))
                        } else {
                            if let Some(k) = v.predictor_train.keys().next() {
                                return Err(p.err(
                                    &["variants", &v.name, "predictor_train", k],
                                    "a predictor variant trains with its `train` table; `predictor_train` sets a \
                                     critic's predictor",
                                ));
                            }
                            (&v.train, vp("train"))
                        };
                        let layers =
                            [(d("predictor_train"), vec!["defaults", "predictor_train"]), (train_table, train_path)];
                        let pt = p.resolve_with(
                            &crate::kinds::train_defaults(Kind::Predictor, preset),
                            &layers,
                            TrainConfig::OPTIONAL_KEYS,
                        )?;
                        if pt.beta_warmup > 0 && (!pc.stochastic || pt.beta_warmup > pt.steps) {
                            // The layer that set it last: the variant's table, else the defaults'.
                            let set_in = layers.iter().rev().find(|(t, _)| t.contains_key("beta_warmup"));
                            let mut at = set_in.map_or(&layers[1].1, |(_, path)| path).clone();
                            at.push("beta_warmup");
                            return Err(p.err(
                                &at,
                                format!(
                                    "beta_warmup = {} : the KL weight's warm-up applies to a stochastic predictor \
                                     and takes at most its {} steps",
                                    pt.beta_warmup, pt.steps
                                ),
                            ));
                        }
                        // A predictor variant is named after itself; a critic's predictor after its
                        // model (one predictor serves every critic of that model), unless the critic
                        // gives its predictor settings of its own: then after the critic, so that two
                        // different predictors never share a name (critics giving the same settings
                        // share the first one's run).
                        let own_settings = !v.predictor_train.is_empty()
                            || v.predictor.keys().any(|k| !["state", "stochastic", "arch"].contains(&k.as_str()));
                        let pname = match (v.kind, own_settings) {
                            (Kind::Predictor, _) => v.name.clone(),
                            (_, true) => format!("predictor-{}", v.name),
                            (_, false) => format!("predictor-{}", pc.name()),
                        };
                        let model = pc.name();
                        // A predictor drives no trials, so the trials' settings are not part of
                        // its identity: a sweep that adds the hard protocol or turns the shadow
                        // decisions off shares its predictors.
                        let predictor_eval = EvalConfig {
                            protocols: crate::eval::standard_only(),
                            shadow_every: EvalConfig::paper(preset).shadow_every,
                            ..eval.clone()
                        };
                        let body = KindConfig::Predictor(PredictorRun {
                            dataset: dataset.clone(),
                            predictor: pc,
                            train: pt,
                            eval: predictor_eval,
                        });
                        let pcfg =
                            RunConfig::new(format!("{}/{pname}/seed{seed}", ds.name), seed, &ds.name, &model, body);
                        let pid = b.add_predictor(pcfg, &v.name, ds_deps.clone());
                        if v.kind == Kind::Predictor {
                            continue;
                        }
                        deps.push(pid.clone());
                        let critic = CriticRun {
                            dataset,
                            predictor_run: Some(PathBuf::from(format!("../{pid}"))),
                            trunk: trunk()?,
                            train: train()?,
                            eval: eval.clone(),
                        };
                        (model, KindConfig::Critic(critic))
                    }
                    Kind::Bc | Kind::Handcrafted => {
                        let body = TrunkRun { dataset, trunk: trunk()?, train: train()?, eval: eval.clone() };
                        let body =
                            if v.kind == Kind::Bc { KindConfig::Bc(body) } else { KindConfig::Handcrafted(body) };
                        (v.kind.name().to_string(), body)
                    }
                    Kind::ForwardConsistency => {
                        let det_linear = PredictorConfig::variant(StateKind::Linear, false);
                        let body = ForwardConsistencyRun {
                            dataset,
                            predictor: p.resolve(&det_linear, &[(&v.predictor, vp("predictor"))])?,
                            trunk: trunk()?,
                            train: train()?,
                            eval: eval.clone(),
                        };
                        (v.kind.name().to_string(), KindConfig::ForwardConsistency(body))
                    }
                    Kind::Reference => {
                        let policy = v.policy.expect("the spec parser requires a reference variant's policy");
                        let body = ReferenceRun { dataset, policy, eval: eval.clone() };
                        (policy.name().to_string(), KindConfig::Reference(body))
                    }
                    Kind::Dataset => unreachable!("the spec parser admits no dataset variants"),
                };
                b.add(RunConfig::new(name, seed, &ds.name, &model, body), &v.name, deps);
            }
        }
    }
    Ok(b.runs)
}

/// The plan for `spec`: every value of its model sections resolved, errors at their position.
pub fn plan(spec: &SweepSpec) -> Result<Plan, SpecError> {
    let runs = resolve_all(spec, &spec.parser())?;
    if runs.iter().all(|r| r.kind == Kind::Dataset) {
        return Err(spec.parser().err(
            &["variants"],
            "the sweep trains nothing: no variant applies to any dataset (see each variant's `datasets`)",
        ));
    }
    Ok(Plan { name: spec.name.clone(), spec_file: spec.file.clone(), runs })
}

/// The cost estimate of a planned run, seconds (see [`crate::kinds::estimate_s`]).
pub fn estimate_s(r: &PlannedRun) -> f64 {
    r.config.as_ref().map(crate::kinds::estimate_s).unwrap_or(0.0)
}

/// Each run's estimated cost plus the costliest chain of runs that wait on it: starting the
/// longest chains first keeps the last minutes of a sweep from being one run on one core.
pub fn critical_paths(plan: &Plan) -> HashMap<String, f64> {
    let mut memo: HashMap<String, f64> = HashMap::new();
    fn walk(id: &str, plan: &Plan, memo: &mut HashMap<String, f64>) -> f64 {
        if let Some(&v) = memo.get(id) {
            return v;
        }
        let own = plan.runs.iter().find(|r| r.id == id).map(estimate_s).unwrap_or(0.0);
        let after = plan
            .runs
            .iter()
            .filter(|r| r.deps.iter().any(|d| d == id))
            .map(|r| walk(&r.id, plan, memo))
            .fold(0.0, f64::max);
        memo.insert(id.to_string(), own + after);
        own + after
    }
    for r in &plan.runs {
        walk(&r.id, plan, &mut memo);
    }
    memo
}

/// The plan's runs in an order to hand to a queue: every run after the runs it reads, and among
/// the runs whose inputs are placed, the longest chain of work first ([`critical_paths`]). A
/// scheduler that starts jobs in submission order (Slurm's default priority) then keeps the
/// sweep's last minutes from being one predictor and its critic on an otherwise idle cluster.
pub fn submission_order(plan: &Plan) -> Vec<&PlannedRun> {
    let cp = critical_paths(plan);
    // Deps outside the plan (none today) never hold a run back: they count as placed.
    let in_plan: HashSet<&str> = plan.runs.iter().map(|r| r.id.as_str()).collect();
    let mut placed: HashSet<&str> = HashSet::new();
    let mut left: Vec<&PlannedRun> = plan.runs.iter().collect();
    let mut out = Vec::with_capacity(left.len());
    while !left.is_empty() {
        let ready =
            |r: &PlannedRun| r.deps.iter().all(|d| placed.contains(d.as_str()) || !in_plan.contains(d.as_str()));
        let next = (0..left.len())
            .filter(|&i| ready(left[i]))
            .max_by(|&a, &b| cp[&left[a].id].total_cmp(&cp[&left[b].id]).then(b.cmp(&a)))
            .expect("a plan's dependencies form no cycle");
        let r = left.remove(next);
        placed.insert(&r.id);
        out.push(r);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    use std::path::Path;

    fn plan_of(text: &str) -> Plan {
        plan(&SweepSpec::parse(Path::new("s.toml"), text).unwrap()).unwrap()
    }

    /// The message of the plan error that `text` (parsed as s.toml) gives.
    fn plan_error(text: &str) -> String {
        plan(&SweepSpec::parse(Path::new("s.toml"), text).unwrap()).unwrap_err().to_string()
    }

    /// The plan's first run of `kind`.
    fn first_of(p: &Plan, kind: Kind) -> PlannedRun {
        p.runs.iter().find(|r| r.kind == kind).unwrap().clone()
    }

    /// A spec of one deterministic predictor variant on `lab`, its predictor table at line 6
    /// with `extra` keys after the state.
    fn det_predictor_spec(state: &str, extra: &str) -> String {
        format!(
            "name = \"z\"\n[datasets.lab]\npreset = \"lab\"\n[variants.p]\nkind = \"predictor\"\n\
             predictor = {{ state = \"{state}\", stochastic = false{extra} }}\n"
        )
    }

    /// An optional key's contract: absent and set to its default, the key is not written and
    /// the id is the same; set, it is written (`written`) and the id differs; each of `bad`
    /// is refused at `line` of s.toml, naming the key.
    fn assert_written_only_when_set(
        key: &str,
        [absent, default, set]: [&str; 3],
        written: &str,
        bad: &[String],
        line: &str,
    ) {
        let id = |t: &str| first_of(&plan_of(t), Kind::Predictor);
        let (off, on) = (id(absent), id(set));
        assert!(!off.config.as_ref().unwrap().to_toml().contains(key));
        assert!(on.config.as_ref().unwrap().to_toml().contains(written));
        assert_ne!(off.id, on.id);
        assert_eq!(off.id, id(default).id);
        for bad in bad {
            let e = plan_error(bad);
            assert!(e.contains(line) && e.contains(key), "{e}");
        }
    }

    #[test]
    fn trial_protocols_must_include_the_standard_one() {
        let text = "name = \"z\"\n[datasets.lab]\npreset = \"lab\"\n[variants.bc]\nkind = \"bc\"\neval = { protocols = [\"hard\"] }\n";
        let e = plan_error(text);
        assert!(e.contains("s.toml:6") && e.contains("must include \"standard\""), "{e}");
        let both = plan_of(&text.replace("[\"hard\"]", "[\"standard\", \"hard\"]"));
        let bc = first_of(&both, Kind::Bc);
        let protocols = &bc.config.as_ref().unwrap().eval().unwrap().protocols;
        assert_eq!(protocols, &[crate::sim::TrialProtocol::Standard, crate::sim::TrialProtocol::Hard]);
        assert!(bc.config.as_ref().unwrap().to_toml().contains("protocols"));
        // Standard alone is not written, so runs planned before protocols existed keep their ids.
        let standard = plan_of(&text.replace("eval = { protocols = [\"hard\"] }\n", ""));
        let bc = first_of(&standard, Kind::Bc);
        assert!(!bc.config.as_ref().unwrap().to_toml().contains("protocols"));
    }

    #[test]
    fn shadow_decisions_are_written_only_off_and_leave_the_predictors_ids_alone() {
        let text = "name = \"z\"\n[datasets.lab]\npreset = \"lab\"\n[variants.c]\nkind = \"critic\"\n\
                    predictor = { state = \"conv\", stochastic = false }\n";
        let off = format!("{text}eval = {{ shadow_every = 0 }}\n");
        let (on, off) = (plan_of(text), plan_of(&off));
        let (c_on, c_off) = (first_of(&on, Kind::Critic), first_of(&off, Kind::Critic));
        assert_eq!(c_on.config.as_ref().unwrap().eval().unwrap().shadow_every, 4);
        assert!(!c_on.config.as_ref().unwrap().to_toml().contains("shadow_every"));
        assert!(c_off.config.as_ref().unwrap().to_toml().contains("shadow_every = 0"));
        assert_ne!(c_on.id, c_off.id);
        assert_eq!(first_of(&on, Kind::Predictor).id, first_of(&off, Kind::Predictor).id);
    }

    #[test]
    fn off_path_states_are_a_critic_key_written_only_when_on() {
        let text = "name = \"z\"\n[datasets.lab]\npreset = \"lab\"\n[variants.c]\nkind = \"critic\"\n\
                    predictor = { state = \"conv\", stochastic = false }\n";
        let on = format!("{text}train = {{ off_path_states = 64 }}\n");
        let (off, on) = (plan_of(text), plan_of(&on));
        let (c_off, c_on) = (first_of(&off, Kind::Critic), first_of(&on, Kind::Critic));
        assert_eq!(c_on.config.as_ref().unwrap().train().unwrap().off_path_states, 64);
        assert!(c_on.config.as_ref().unwrap().to_toml().contains("off_path_states = 64"));
        // Off, the key is not written: critics planned before it existed keep their ids.
        assert!(!c_off.config.as_ref().unwrap().to_toml().contains("off_path_states"));
        assert_ne!(c_on.id, c_off.id);
        // Another kind refuses it, at its line.
        let bc = "name = \"z\"\n[datasets.lab]\npreset = \"lab\"\n[variants.b]\nkind = \"bc\"\n\
                  train = { off_path_states = 64 }\n";
        let e = plan_error(bc);
        assert!(e.contains("s.toml:6") && e.contains("off_path_states"), "{e}");
    }

    #[test]
    fn lr_schedule_is_written_only_when_not_constant() {
        let text = "name = \"z\"\n[datasets.lab]\npreset = \"lab\"\n[variants.c]\nkind = \"critic\"\n\
                    predictor = { state = \"conv\", stochastic = false }\n";
        let on = format!("{text}predictor_train = {{ lr_schedule = \"cosine\" }}\n");
        let (off, on) = (plan_of(text), plan_of(&on));
        let (p_off, p_on) = (first_of(&off, Kind::Predictor), first_of(&on, Kind::Predictor));
        assert_eq!(p_on.config.as_ref().unwrap().train().unwrap().lr_schedule, crate::train::LrSchedule::Cosine);
        assert!(p_on.config.as_ref().unwrap().to_toml().contains("lr_schedule = \"cosine\""));
        // Constant, the key is not written: runs planned before it existed keep their ids.
        assert!(!p_off.config.as_ref().unwrap().to_toml().contains("lr_schedule"));
        assert_ne!(p_on.id, p_off.id);
        // A misspelt schedule is refused at its line.
        let bad = format!("{text}predictor_train = {{ lr_schedule = \"cosin\" }}\n");
        let e = plan_error(&bad);
        assert!(e.contains("s.toml:7") && e.contains("lr_schedule"), "{e}");
    }

    #[test]
    fn fuse_kernel_is_written_only_when_wider_and_only_for_the_conv_state() {
        assert_written_only_when_set(
            "fuse_kernel",
            [
                &det_predictor_spec("conv", ""),
                &det_predictor_spec("conv", ", fuse_kernel = 1"),
                &det_predictor_spec("conv", ", fuse_kernel = 3"),
            ],
            "fuse_kernel = 3",
            &[det_predictor_spec("linear", ", fuse_kernel = 3"), det_predictor_spec("conv", ", fuse_kernel = 2")],
            "s.toml:6",
        );
    }

    #[test]
    fn beta_warmup_is_written_only_when_set_and_only_for_stochastic_predictors() {
        let text = |stochastic: bool, train: &str| {
            format!(
                "name = \"z\"\n[datasets.lab]\npreset = \"lab\"\n[variants.p]\nkind = \"predictor\"\n\
                 predictor = {{ state = \"conv\", stochastic = {stochastic} }}\ntrain = {{ steps = 100{train} }}\n"
            )
        };
        assert_written_only_when_set(
            "beta_warmup",
            [&text(true, ""), &text(true, ", beta_warmup = 0"), &text(true, ", beta_warmup = 50")],
            "beta_warmup = 50",
            &[text(false, ", beta_warmup = 50"), text(true, ", beta_warmup = 101")],
            "s.toml:7",
        );
    }

    #[test]
    fn mix_kernel_is_written_only_when_set_and_only_for_the_linear_state() {
        assert_written_only_when_set(
            "mix_kernel",
            [
                &det_predictor_spec("linear", ""),
                &det_predictor_spec("linear", ", mix_kernel = 0"),
                &det_predictor_spec("linear", ", mix_kernel = 3"),
            ],
            "mix_kernel = 3",
            &[
                det_predictor_spec("conv", ", mix_kernel = 3"),
                det_predictor_spec("linear", ", mix_kernel = 2"),
                det_predictor_spec("linear", ", mix_kernel = 3, skips = false"),
            ],
            "s.toml:6",
        );
    }

    #[test]
    fn trial_protocols_leave_the_predictors_ids_alone() {
        let text =
            "name = \"z\"\n[datasets.lab]\npreset = \"lab\"\n[defaults.eval]\nprotocols = [\"standard\", \"hard\"]\n\
                    [variants.c]\nkind = \"critic\"\npredictor = { state = \"conv\", stochastic = false }\n";
        let ids = |p: &Plan, kind: Kind| -> Vec<String> {
            p.runs.iter().filter(|r| r.kind == kind).map(|r| r.id.clone()).collect()
        };
        let (both, standard) = (plan_of(text), plan_of(&text.replace(", \"hard\"", "")));
        assert_eq!(ids(&both, Kind::Predictor), ids(&standard, Kind::Predictor));
        assert_eq!(ids(&both, Kind::Predictor).len(), 1);
        // The critic drives the trials: its id changes with them.
        assert_ne!(ids(&both, Kind::Critic), ids(&standard, Kind::Critic));
    }

    #[test]
    fn the_counterfactual_curve_is_written_only_off_its_default() {
        let text = "name = \"z\"\n[datasets.lab]\npreset = \"lab\"\n[variants.p]\nkind = \"predictor\"\n";
        let toml_of = |text: &str| {
            let run = first_of(&plan_of(text), Kind::Predictor).config.unwrap();
            (run.eval().unwrap().counterfactual_curve_states, run.to_toml())
        };
        // The default is not written, so runs planned before the curve existed keep their ids.
        let (n, toml) = toml_of(text);
        assert!(n == 16 && !toml.contains("counterfactual_curve_states"), "{toml}");
        let (n, toml) = toml_of(&format!("{text}eval = {{ counterfactual_curve_states = 0 }}\n"));
        assert!(n == 0 && toml.contains("counterfactual_curve_states = 0"), "{toml}");
        let bad = format!("{text}eval = {{ counterfactual_curve_states = \"many\" }}\n");
        let e = plan_error(&bad);
        assert!(e.contains("s.toml:6") && e.contains("counterfactual_curve_states"), "{e}");
    }

    #[test]
    fn critics_whose_predictors_differ_get_predictors_of_different_names() {
        let p = plan_of(
            r#"name = "z"
[datasets.lab]
preset = "lab"
[variants.stoch-conv]
kind = "critic"
predictor = { state = "conv", stochastic = true }
[variants.stoch-conv-z1]
kind = "critic"
predictor = { state = "conv", stochastic = true, zc = 1 }
[variants.also-default]
kind = "critic"
predictor = { state = "conv", stochastic = true }
"#,
        );
        let mut preds: Vec<&str> =
            p.runs.iter().filter(|r| r.kind == Kind::Predictor).map(|r| r.name.as_str()).collect();
        preds.sort_unstable();
        assert_eq!(preds, ["lab/predictor-stoch-conv-z1/seed1", "lab/predictor-stoch-conv/seed1"]);
        // The two critics with the default predictor share it.
        let shared = p.runs.iter().find(|r| r.name == "lab/predictor-stoch-conv/seed1").unwrap();
        assert_eq!(shared.variants, ["also-default", "stoch-conv"]);
    }

    #[test]
    fn critics_giving_their_predictor_the_same_settings_share_one_run() {
        let p = plan_of(
            r#"name = "z"
[datasets.lab]
preset = "lab"
[variants.turns-l1]
kind = "critic"
predictor = { state = "conv", stochastic = false }
predictor_train = { counterfactual_pairs = 16 }
[variants.turns-centred]
kind = "critic"
predictor = { state = "conv", stochastic = false }
predictor_train = { counterfactual_pairs = 16 }
train = { critic_loss = "centred-l1" }
[variants.turns-8]
kind = "critic"
predictor = { state = "conv", stochastic = false }
predictor_train = { counterfactual_pairs = 8 }
"#,
        );
        let preds: Vec<&PlannedRun> = p.runs.iter().filter(|r| r.kind == Kind::Predictor).collect();
        assert_eq!(preds.len(), 2, "{:?}", preds.iter().map(|r| &r.name).collect::<Vec<_>>());
        let shared = preds.iter().find(|r| r.variants.len() == 2).expect("one predictor serves two critics");
        assert_eq!(shared.variants, ["turns-centred", "turns-l1"]);
        let critics: Vec<&PlannedRun> = p.runs.iter().filter(|r| r.kind == Kind::Critic).collect();
        assert_eq!(critics.len(), 3);
        assert_eq!(critics.iter().filter(|c| c.deps.contains(&shared.id)).count(), 2);
    }

    #[test]
    fn the_longest_chain_of_work_comes_first() {
        let text = r#"name = "p"
[datasets.lab]
preset = "lab"
trajectories = 3
[variants.det-conv]
kind = "critic"
predictor = { state = "conv", stochastic = false }
[variants.bc]
kind = "bc"
train = { steps = 10 }
"#;
        let spec = crate::sweep::spec::SweepSpec::parse(std::path::Path::new("s.toml"), text).unwrap();
        let plan = plan(&spec).unwrap();
        let cp = critical_paths(&plan);
        let of = |kind: Kind| plan.runs.iter().find(|r| r.kind == kind).map(|r| cp[&r.id]).unwrap();
        let est = |kind: Kind| plan.runs.iter().find(|r| r.kind == kind).map(estimate_s).unwrap();
        // A predictor's chain is itself plus its critic; the critic's is its own cost only.
        assert!((of(Kind::Predictor) - est(Kind::Predictor) - of(Kind::Critic)).abs() < 1e-9);
        assert_eq!(of(Kind::Critic), est(Kind::Critic));
        // The dataset waits on nothing and everything waits on it: its chain is the longest.
        assert!(of(Kind::Dataset) > of(Kind::Predictor) && of(Kind::Predictor) > of(Kind::Bc));
    }

    #[test]
    fn runs_are_submitted_after_their_inputs_and_the_longest_chain_first() {
        let plan = plan_of(
            "name = \"p\"\n[datasets.lab]\npreset = \"lab\"\ntrajectories = 3\n[variants.bc]\nkind = \"bc\"\ntrain = { steps = 10 }\n[variants.det-conv]\nkind = \"critic\"\npredictor = { state = \"conv\", stochastic = false }\n",
        );
        let order: Vec<Kind> = submission_order(&plan).iter().map(|r| r.kind).collect();
        // bc comes before the predictor in the plan, but the predictor's chain (it and its
        // critic) is the longer one, and the critic's own is longer than bc's 10 steps.
        assert_eq!(order, [Kind::Dataset, Kind::Predictor, Kind::Critic, Kind::Bc]);
        assert_eq!(plan.runs.iter().map(|r| r.kind).collect::<Vec<_>>()[1], Kind::Bc, "the plan itself lists bc first");
    }
}
