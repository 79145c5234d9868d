//! The `Reference` FMU: the desired link angle and its first four time
//! derivatives, in closed form, for a constant, a sine or a smooth
//! point-to-point move.

use crate::control::Trajectory;
use fmi_exporter::declare_variables;
use fmi_exporter::model::DefaultExperiment;
use fmi_exporter::{Model, ModelSpec, Values, Variable};

/// Values of the `shape` parameter.
pub const SHAPE_CONSTANT: i32 = 0;
pub const SHAPE_SINE: i32 = 1;
pub const SHAPE_POINT_TO_POINT: i32 = 2;

declare_variables! {
    pub enum Var {
        Xd = Variable::real("xd", "Desired link angle xd(t)").computed_output().unit("rad").display_unit("deg"),
        Dxd = Variable::real("dxd", "xd'(t), exact").computed_output().unit("rad/s"),
        D2xd = Variable::real("d2xd", "xd''(t), exact").computed_output().unit("rad/s2"),
        D3xd = Variable::real("d3xd", "xd'''(t), exact").computed_output().unit("rad/s3"),
        D4xd = Variable::real("d4xd", "xd''''(t), exact").computed_output().unit("rad/s4"),
        Shape = Variable::integer(
            "shape",
            "0 = constant (value); 1 = sine (offset + amplitude sin(omega t + phase)); \
             2 = point-to-point (start to end from start_time over duration, smooth up to the 4th derivative)"
        ).parameter(SHAPE_SINE as f64).fixed().min(SHAPE_CONSTANT as f64).max(SHAPE_POINT_TO_POINT as f64),
        Value = Variable::real("value", "Constant reference (shape 0)").parameter(0.0).unit("rad").display_unit("deg"),
        Amplitude = Variable::real("amplitude", "Sine amplitude (shape 1)").parameter(1.0).unit("rad").display_unit("deg"),
        Omega = Variable::real("omega", "Sine angular frequency (shape 1)").parameter(0.5).unit("rad/s"),
        Phase = Variable::real("phase", "Sine phase at t = 0 (shape 1)").parameter(0.0).unit("rad"),
        Offset = Variable::real("offset", "Sine offset (shape 1)").parameter(0.0).unit("rad").display_unit("deg"),
        Start = Variable::real("start", "Angle before the move (shape 2)").parameter(0.0).unit("rad").display_unit("deg"),
        End = Variable::real("end", "Angle after the move (shape 2)").parameter(1.0).unit("rad").display_unit("deg"),
        StartTime = Variable::real("start_time", "Time the move starts (shape 2)").parameter(0.0).unit("s"),
        Duration = super::common::parameter(Trajectory::DURATION, "Duration of the move (shape 2)").unit("s"),
    }
}

pub static SPEC: ModelSpec = ModelSpec {
    name: "Reference",
    description: "Reference trajectory for the link angle with exact derivatives up to the fourth",
    variables: Var::VARIABLES,
    units: super::units::UNITS,
    provenance: &super::PROVENANCE,
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 20.0, step_size: 1e-3 },
    capabilities: fmi_exporter::Capabilities::ALL,
    log_categories: &[],
    documentation_html: include_str!("reference.html"),
    create: || Box::new(ReferenceModel { trajectory: None }),
};

/// The reference is a function of time and parameters only: no state.
struct ReferenceModel {
    /// The trajectory of the current parameters (`parameters_changed`,
    /// which the exporter calls before anything is computed).
    trajectory: Option<Trajectory>,
}

/// The trajectory the parameters in `values` describe.
#[inline]
pub fn trajectory(values: &Values) -> Trajectory {
    match values.integer(Var::Shape) {
        SHAPE_CONSTANT => Trajectory::Constant { value: values[Var::Value] },
        SHAPE_SINE => Trajectory::Sine {
            amplitude: values[Var::Amplitude],
            angular_frequency: values[Var::Omega],
            phase: values[Var::Phase],
            offset: values[Var::Offset],
        },
        // The declared range of `shape` leaves only the point-to-point move.
        _ => Trajectory::PointToPoint {
            start: values[Var::Start],
            end: values[Var::End],
            start_time: values[Var::StartTime],
            duration: values[Var::Duration],
        },
    }
}

impl Model for ReferenceModel {
    fn validate(&self, values: &Values) -> Result<(), String> {
        trajectory(values).validate()
    }

    fn parameters_changed(&mut self, values: &Values) {
        self.trajectory = Some(trajectory(values));
    }

    fn update_outputs(&mut self, values: &mut Values, time: f64) {
        let Some(trajectory) = &self.trajectory else { return };
        let sample = trajectory.sample(time);
        values.write(
            [Var::Xd, Var::Dxd, Var::D2xd, Var::D3xd, Var::D4xd],
            [sample.xd, sample.dxd, sample.d2xd, sample.d3xd, sample.d4xd],
        );
    }

    /// The step leaves the outputs at the step's end, so a host that reads
    /// them there (most do) costs no second evaluation.
    fn outputs_current_after_step(&self) -> bool {
        true
    }

    fn do_step(&mut self, values: &mut Values, time: f64, step: f64) -> Result<(), String> {
        self.update_outputs(values, time + step);
        Ok(())
    }

    /// The outputs depend on time and the parameters only, and the model
    /// has no inputs or states: every directional derivative is 0.
    fn directional_derivative(&self, _: &Values, _: f64, _: &Values, _: &mut Values) -> Result<(), String> {
        Ok(())
    }
}
