//! The experiments' fixed-size controllers keep the columns the step streams through (θ and the firing strengths
//! of both buffers) on 64-byte cache lines, wherever the controller lies: on the stack, in a box, after steps.

use nalgebra::{DefaultAllocator, Dim, DimMul, OMatrix, OVector};
use nfcore::dims::ControllerAllocator;
use nfcore::{Controller, Real, Reference};
use nfpaper::{pendulum, robot};

fn check<T, N, P, K, L, M>(mut ctrl: Controller<T, N, P, K, L, M>)
where
    T: Real,
    N: DimMul<N>,
    P: Dim,
    K: Dim,
    L: Dim,
    M: Dim,
    DefaultAllocator: ControllerAllocator<N, P, K, L, M>,
{
    let on_cache_lines = |ctrl: &Controller<T, N, P, K, L, M>| {
        let strengths = ctrl.strengths(0).expect("subsystem 0");
        [ctrl.parameters().theta_c.as_ptr(), strengths.as_ptr()]
            .iter()
            .all(|pointer| pointer.addr() % 64 == 0)
    };
    assert!(on_cache_lines(&ctrl));
    let design = ctrl.design();
    let (n, p) = (N::from_usize(design.subsystems()), P::from_usize(design.order()));
    let x = OMatrix::<T, P, N>::from_element_generic(p, n, T::lit(0.1));
    let reference = Reference {
        trajectory: OMatrix::zeros_generic(p, n),
        feedforward: OVector::zeros_generic(n, nalgebra::U1),
    };
    for _ in 0..2 {
        // A step flips the working and the live buffer of the firing strengths.
        ctrl.step(&x, &reference, T::lit(1e-3)).expect("a finite step");
        assert!(on_cache_lines(&ctrl));
    }
    let boxed = Box::new((0_u8, ctrl));
    assert!(on_cache_lines(&boxed.1));
}

#[test]
fn fixed_size_buffers_start_on_cache_lines() {
    check(pendulum::controller::<f64>(0).expect("the pendulum's design"));
    check(pendulum::controller::<f32>(0).expect("the pendulum's design"));
    let deadzone = robot::DEADZONES[0];
    check(robot::controller::<f64>(deadzone, 0).expect("the robot's design"));
    check(robot::controller::<f32>(deadzone as f32, 0).expect("the robot's design"));
}
