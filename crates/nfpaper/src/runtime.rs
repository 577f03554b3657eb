//! A controller with runtime sizes (`Dyn`, as the Python bindings hold it) driven by the fixed-size loop: its
//! state and target buffers are allocated once, so a step copies and does not allocate.

use nalgebra::{DMatrix, DVector, Dyn, SMatrix, SVector};
use nfcore::{Controller, Error, Hold, Real, Reference, Result, StepOptions};

use crate::closed_loop::{Step, Told, Tracker};

/// The runtime-sized nfcore controller.
pub type DynController<T> = Controller<T, Dyn, Dyn, Dyn, Dyn, Dyn>;

/// `controller` with the buffers of the loop's fixed sizes.
#[derive(Debug)]
pub struct Runtime<'a, T: Real> {
    controller: &'a mut DynController<T>,
    state: DMatrix<T>,
    target: Reference<T, Dyn, Dyn>,
    limits: DVector<T>,
}

impl<'a, T: Real> Runtime<'a, T> {
    /// Wraps `controller` (of `subsystems` subsystems of order `order`).
    pub fn new(controller: &'a mut DynController<T>) -> Self {
        let (n, p) = (controller.design().subsystems(), controller.design().order());
        Self {
            controller,
            state: DMatrix::zeros(p, n),
            target: Reference {
                trajectory: DMatrix::zeros(p, n),
                feedforward: DVector::zeros(n),
            },
            limits: DVector::zeros(n),
        }
    }

    /// The controller.
    pub fn controller(&self) -> &DynController<T> {
        self.controller
    }
}

impl<T: Real, const P: usize, const U: usize> Tracker<T, P, U> for Runtime<'_, T> {
    fn track(
        &mut self,
        state: &SMatrix<T, P, U>,
        target: &Reference<T, nalgebra::Const<P>, nalgebra::Const<U>>,
        dt: T,
    ) -> Result<Step<T, U>> {
        self.track_with(
            state,
            target,
            dt,
            &Told {
                input_limits: None,
                missing: false,
            },
        )
    }

    /// The limits go to nfcore's saturation-aware step, a missing measurement to its hold (the last control).
    fn track_with(
        &mut self,
        state: &SMatrix<T, P, U>,
        target: &Reference<T, nalgebra::Const<P>, nalgebra::Const<U>>,
        dt: T,
        told: &Told<T, U>,
    ) -> Result<Step<T, U>> {
        if self.state.shape() != (P, U) {
            return Err(Error::Dimension {
                name: "controller (subsystems × order) for this plant",
                expected: P * U,
                found: self.state.len(),
            });
        }
        copy(state.as_slice(), self.state.as_mut_slice());
        copy(target.trajectory.as_slice(), self.target.trajectory.as_mut_slice());
        copy(target.feedforward.as_slice(), self.target.feedforward.as_mut_slice());
        if told.missing {
            self.state.fill(T::zero() / T::zero());
        }
        if let Some(limits) = told.input_limits.as_ref() {
            copy(limits.as_slice(), self.limits.as_mut_slice());
        }
        let options = StepOptions {
            input_limits: told.input_limits.as_ref().map(|_| &self.limits),
            on_missing: told.missing.then_some(Hold::Last),
            ..StepOptions::default()
        };
        let report = self.controller.step_with(&self.state, &self.target, dt, &options)?;
        let entry = |v: &DVector<T>, i: usize| v.get(i).copied().unwrap_or_else(T::zero);
        Ok(Step {
            u: SVector::from_fn(|i, _| entry(report.u, i)),
            sigma: SVector::from_fn(|i, _| entry(report.sigma, i)),
            in_deadzone: report.in_deadzone,
            supervised: report.supervisor.intervened(),
            adapted: report.adapted,
            projected: report.projected,
            lyapunov: report.lyapunov,
        })
    }

    fn norms(&self) -> [[T; 3]; U] {
        core::array::from_fn(|i| {
            let nan = T::zero() / T::zero();
            let (c, a, w) = self.controller.parameters().norms(i).unwrap_or((nan, nan, nan));
            [c, a, w]
        })
    }
}

/// Copies `from` into `to` entry by entry (equal lengths checked by the caller).
fn copy<T: Copy>(from: &[T], to: &mut [T]) {
    to.iter_mut().zip(from).for_each(|(t, &f)| *t = f);
}
