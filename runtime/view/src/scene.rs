//! What the page animates: each frame's pose at every sample, from the
//! spec's frames at the run's parameter values and the table's coordinates
//! and inputs (the numeric reference's kinematics, the one evaluation of a
//! spec's frames outside the generator); the bodies drawn in them; and the
//! applied forces, each at a point fixed in its frame.

use boxfish_model_spec::Spec;
use boxfish_reference::reference::Reference;
use boxfish_sim::robot::Robot;
use nalgebra::{Rotation3, UnitQuaternion};

use crate::shapes::{self, Drawn};
use crate::table::SampleTable;

/// One frame through the run.
#[derive(Debug, Clone)]
pub struct FrameTrack {
    pub name: String,
    /// Its origin, earth axes, m.
    pub position: Vec<[f64; 3]>,
    /// Its rotation (own axes to earth) as a unit quaternion `[x, y, z, w]`.
    pub rotation: Vec<[f64; 4]>,
}

/// A body: the frame it is fixed in and how it is drawn there.
#[derive(Debug, Clone)]
pub struct BodyView {
    pub name: String,
    pub frame: usize,
    pub drawn: Drawn,
}

/// An applied force: its point in its frame, and the table's columns of
/// its earth components (`F_<name>_X, _Y, _Z`).
#[derive(Debug, Clone)]
pub struct ForceView {
    pub name: String,
    pub frame: usize,
    pub point: [f64; 3],
    pub columns: [String; 3],
}

/// The frames, bodies and forces of a run.
#[derive(Debug, Clone)]
pub struct Scene {
    pub frames: Vec<FrameTrack>,
    pub bodies: Vec<BodyView>,
    /// The body fixed in the root frame (the one the coordinates move).
    pub root: usize,
    pub forces: Vec<ForceView>,
}

/// The numeric reference of `spec` at `model`'s parameter values.
pub fn reference_at(spec: &Spec, model: &Robot) -> Result<Reference, String> {
    let mut r = Reference::new(spec)?;
    for p in &spec.parameters {
        if let Some(v) = model.parameter(&p.name) {
            r.set_parameter(&p.name, v)?;
        }
    }
    Ok(r)
}

impl Scene {
    /// The scene of `table` (a run of `model`, built from `spec`); `path`
    /// names the table in messages.
    pub fn new(
        spec: &Spec,
        model: &Robot,
        table: &SampleTable,
        path: &str,
    ) -> Result<Scene, String> {
        let reference = reference_at(spec, model)?;
        let q_columns = spec
            .coordinates
            .iter()
            .map(|c| table.require(&c.name, path))
            .collect::<Result<Vec<_>, _>>()?;
        let u_columns = spec
            .inputs
            .iter()
            .map(|c| table.require(&c.name, path))
            .collect::<Result<Vec<_>, _>>()?;
        let n = table.len();
        let mut frames: Vec<FrameTrack> = spec
            .frames
            .iter()
            .map(|f| FrameTrack {
                name: f.name.clone(),
                position: Vec::with_capacity(n),
                rotation: Vec::with_capacity(n),
            })
            .collect();
        let mut q = vec![0.0; q_columns.len()];
        let mut u = vec![0.0; u_columns.len()];
        // Poses only: the rates are left at zero.
        let (qd, ud) = (vec![0.0; q.len()], vec![0.0; u.len()]);
        for i in 0..n {
            for (v, c) in q.iter_mut().zip(&q_columns) {
                *v = c[i];
            }
            for (v, c) in u.iter_mut().zip(&u_columns) {
                *v = c[i];
            }
            // Every frame from one walk down the tree.
            let motions = reference.frame_motions(&q, &qd, &u, &ud);
            for (track, m) in frames.iter_mut().zip(motions) {
                track.position.push(m.origin);
                let r = Rotation3::from_matrix_unchecked(m.rotation);
                let c = UnitQuaternion::from_rotation_matrix(&r).coords;
                track.rotation.push([c.x, c.y, c.z, c.w]);
            }
        }
        let bodies = spec
            .bodies
            .iter()
            .map(|b| {
                Ok(BodyView {
                    name: b.name.clone(),
                    frame: b.frame,
                    drawn: shapes::drawn(b, &reference)?,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        let mut forces = Vec::new();
        for f in &spec.forces {
            let columns = ["X", "Y", "Z"].map(|a| format!("F_{}_{a}", f.name));
            // A force the table does not record is not drawn.
            if columns.iter().all(|c| table.column(c).is_some()) {
                forces.push(ForceView {
                    name: f.name.clone(),
                    frame: f.frame,
                    point: reference.resolve_point(&f.point)?,
                    columns,
                });
            }
        }
        let root = spec.bodies.iter().position(|b| b.frame == 0).unwrap_or(0);
        Ok(Scene {
            frames,
            bodies,
            root,
            forces,
        })
    }
}
