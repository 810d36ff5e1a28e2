//! Skills bound to states: started once a macrostep has settled, cancelled when their state is
//! exited, ended by `done.invoke.ID` / `error.invoke.ID` or by their timeout.

use super::super::model::Invoke;
use super::super::trace::{Effect, MacrostepTrace};
use super::timers::TimerKind;
use super::{Interpreter, SkillRunner};

impl Interpreter {
    pub(super) fn invoke(&self, i: usize) -> &Invoke {
        &self.chart.states[self.inv[i].state].invokes[self.inv[i].slot]
    }

    pub(super) fn start_invoke(
        &mut self,
        i: usize,
        trace: &mut MacrostepTrace,
        runner: &mut dyn SkillRunner,
    ) {
        let chart = self.chart.clone();
        let inv = &chart.states[self.inv[i].state].invokes[self.inv[i].slot];
        let mut args = serde_json::Map::new();
        for (name, _, spec) in &inv.with {
            match self.eval_spec(spec) {
                Ok(v) => {
                    args.insert(name.clone(), v);
                }
                Err(msg) => {
                    self.raise_error(format!("invoke `{}`: {msg}", inv.id), trace);
                    return;
                }
            }
        }
        let args = serde_json::Value::Object(args);
        runner.start(&inv.id, &inv.skill, inv.node.as_deref(), &args);
        trace.actions.push(Effect::StartSkill { invoke_id: inv.id.clone(), skill: inv.skill.clone(), args });
        self.inv[i].active = true;
        if let Some(ms) = inv.timeout_ms {
            self.inv[i].timeout_seq = Some(self.schedule(ms, TimerKind::Timeout(i), None));
        }
    }

    pub(super) fn cancel_invoke(
        &mut self,
        i: usize,
        trace: &mut MacrostepTrace,
        runner: &mut dyn SkillRunner,
    ) {
        if !self.inv[i].active {
            return;
        }
        self.inv[i].active = false;
        if let Some(seq) = self.inv[i].timeout_seq.take() {
            self.timers.remove(&seq);
        }
        let id = self.invoke(i).id.clone();
        runner.cancel(&id);
        trace.actions.push(Effect::CancelSkill { invoke_id: id });
    }
}
