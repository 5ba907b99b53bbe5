//! The recursive route for people (docs/model.md 12): the equations
//! page's section on the recursion, and the derivative texts of a spec that
//! only the recursive route derives (the snapshot tests read them).

use std::collections::HashMap;

use symbolica::atom::{Atom, Symbol};

use crate::derive::algebra::Vec3;
use crate::derive::recursive::{Program, Water};
use crate::emit::emitter::Emitter;
use crate::emit::printing::plain;
use crate::emit::recursive::Recursive;

/// The recursion as the equations page shows it (docs/model.md 12): the
/// rules, each frame's joint and inertia, and the program of the fused
/// evaluation, one binding per line.
pub fn recursion_section(emitter: &Emitter<'_>) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let Some(rec) = emitter.rec else {
        return s;
    };
    let spec = emitter.spec;
    let _ = writeln!(
        s,
        "## Recursion\n\n\
         Each frame $f$ with parent $p$, local rotation $E_f$ (own axes to the parent's), origin $d_f$ in the parent's axes \
         and joint angular velocity $\\omega^J_f$ (own axes) has the twist $V_f = (\\omega_f, v_f)$ in its own axes:\n\n\
         $$\\omega_f = E_f^T \\omega_p + \\omega^J_f, \\qquad v_f = E_f^T (v_p + \\omega_p \\times d_f + \\dot d_f)$$\n\n\
         and, differentiating the components, $\\dot\\omega_f = E_f^T \\dot\\omega_p + \\omega_f \\times \\omega^J_f + \\dot\\omega^J_f$, \
         $\\dot v_f = E_f^T (\\dot v_p + \\dot\\omega_p \\times d_f + \\omega_p \\times \\dot d_f + \\ddot d_f) - \\omega^J_f \\times v_f$. \
         The frame's share of the Lagrangian (its bodies, and its water times the scale) is $T_f = \\tfrac12 V_f^T I_f V_f$, with \
         $I_f$ its Hessian in the twist; its momentum is $(l, p) = I_f V_f$ and its Euler-Poincare (Kirchhoff) wrench \
         $n = \\dot l + \\omega \\times l + v \\times p$, $f = \\dot p + \\omega \\times p$, less the applied forces $(\\sum r \\times F, \\sum F)$. \
         Wrenches are carried to the parent by $f_p \\mathrel{{+}}= E f$, $n_p \\mathrel{{+}}= E n + d \\times E f$; the root's, in the earth's axes, \
         projected on each coordinate's twist $S_k$, gives $f_k + Q_k = -S_k \\cdot W$. Composite inertias are carried the same way \
         (mass, first moment and rotational inertia about the origin, and the water's general part), and $M = S^T I_c S$ at the root. \
         An input's torque is its joint's twist per unit rate dotted with the wrench its joint transmits.\n"
    );
    let _ = writeln!(s, "### Each frame's joint and inertia\n");
    for (k, f) in spec.frames.iter().enumerate() {
        let fd = &rec.frames[k];
        let w: Vec<String> = fd.joint_omega.iter().map(plain).collect();
        let d: Vec<String> = fd.offset.iter().map(plain).collect();
        let _ = writeln!(
            s,
            "- `{}` (parent `{}`): $d$ = [{}], $\\omega^J$ = [{}]",
            f.name,
            f.parent.map_or("earth", |p| spec.frames[p].name.as_str()),
            d.join(", "),
            w.join(", ")
        );
        for (what, i6) in [("bodies", &fd.bodies), ("water", &fd.water)] {
            if let Some(i6) = i6 {
                let names = ["w_x", "w_y", "w_z", "v_x", "v_y", "v_z"];
                let mut entries = Vec::new();
                for i in 0..6 {
                    for j in i..6 {
                        if !i6[i][j].is_zero() {
                            entries.push(format!(
                                "I[{},{}] = {}",
                                names[i],
                                names[j],
                                plain(&i6[i][j])
                            ));
                        }
                    }
                }
                let _ = writeln!(s, "  - inertia of its {what}: {}", entries.join("; "));
            }
        }
    }
    let mut prog = Program::new(spec);
    let r = Recursive {
        emitter,
        rec,
        variants: &[],
    };
    let (e, motion) = r.start(&mut prog);
    let acc = rec.accelerations(&mut prog, &e, &motion, false);
    let h = rec.momenta(&mut prog, &motion, Water::Off);
    let inertial = rec.inertial_wrenches(&motion, &acc, &h, Water::Off);
    let w = rec.carry(&mut prog, &e, inertial, "");
    let rhs = r.rhs(&mut prog, &e, &w[0]);
    let mass = rec.mass_matrix(&mut prog, &e, Water::Off);
    let mut outputs = crate::derive::algebra::upper_triangle(&mass);
    outputs.extend(rhs.iter().cloned());
    prog.prune(&outputs);
    let _ = writeln!(
        s,
        "\n### The program\n\nThe bodies' forcing (no applied force, the water's scale 0) and M, one binding per line as the \
         generated code computes them (`cos_a`, `sin_a` the cosine and sine of angle `a`):\n\n```text"
    );
    for (sym, expr) in prog.lets() {
        let _ = writeln!(s, "{} = {}", sym.get_stripped_name(), plain(expr));
    }
    let n = spec.coordinates.len();
    let mut k = 0;
    for i in 0..n {
        for j in i..n {
            let _ = writeln!(s, "M[{i}][{j}] = {}", plain(&outputs[k]));
            k += 1;
        }
    }
    for (i, f) in rhs.iter().enumerate() {
        let _ = writeln!(s, "forcing[{i}] = {}", plain(f));
    }
    let _ = writeln!(s, "```\n");
    s
}

/// The derivative texts of a spec that only the recursive route derives:
/// each frame's velocity rule and inertia, and M in terms of the composite
/// inertias, one section each.
pub fn derivative_texts(emitter: &Emitter<'_>) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let Some(rec) = emitter.rec else {
        return s;
    };
    let spec = emitter.spec;
    let mut section = |title: String, body: String| {
        let _ = writeln!(s, "== {title} ==\n{body}\n");
    };
    let mut prog = Program::new(spec);
    rec.trigonometry(&mut prog);
    let e = rec.rotations(&mut prog);
    let mass = rec.mass_matrix(&mut prog, &e, Water::On);
    let mut vprog = Program::new(spec);
    let r = Recursive {
        emitter,
        rec,
        variants: &[],
    };
    let (_, motion) = r.start(&mut vprog);
    let defs: HashMap<Symbol, Atom> = vprog.lets().map(|(s, e)| (*s, e.clone())).collect();
    let text = |v: &Vec3| -> String {
        let parts: Vec<String> = v
            .iter()
            .map(|a| {
                let a = match a.as_view() {
                    symbolica::atom::AtomView::Var(x) => {
                        defs.get(&x.get_symbol()).cloned().unwrap_or(a.clone())
                    }
                    _ => a.clone(),
                };
                plain(&a)
            })
            .collect();
        format!("[{}]", parts.join(",\n "))
    };
    for (k, f) in spec.frames.iter().enumerate() {
        section(format!("omega {}", f.name), text(&motion.omega[k]));
        section(format!("v {}", f.name), text(&motion.velocity[k]));
    }
    for (i, row) in mass.iter().enumerate() {
        for (j, x) in row.iter().enumerate().skip(i) {
            section(format!("M[{i}][{j}]"), plain(x));
        }
    }
    s
}
