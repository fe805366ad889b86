//! The simulated worlds: a kinematic chain and a cupboard.
//!
//! Builds a 4-box chain (a prismatic joint between the yellow and the red
//! box, locked until the revolute joint at the right end has been turned)
//! and a cupboard with a lever door and a drawer from
//! [`relkin::sim::world`] specs, runs the same actions in the rapier3d
//! simulator ([`relkin::sim::physics::PhysicsSim`], joints perceived from
//! the parts' relative motion) and in its symbolic twin
//! ([`relkin::sim::symbolic::SymbolicSim`]), and prints per action the
//! reward and the joints each perceived.
//!
//! Run it with
//!
//! ```sh
//! cargo run --release --example simulate
//! ```

use relkin::sim::Simulator;
use relkin::sim::physics::{PhysicsConfig, PhysicsSim};
use relkin::sim::symbolic::SymbolicSim;
use relkin::sim::world::{
    Action, ActionKind, ChainSpec, Colour, DoorMechanism, DrawerHandle, Element, FurnitureSpec,
    HandleKind, HingeSide, ObjectSpec, PartId, Role, Size, WorldOptions,
};
use std::error::Error;

/// One line per action: its literal, the reward and the new joints.
fn run(sim: &mut dyn Simulator, actions: &[Action]) -> Result<Vec<String>, Box<dyn Error>> {
    let mut lines = Vec::new();
    for a in actions {
        let (name, args) = sim.world().action_literal(a)?;
        let out = sim.step(a)?;
        let mut joints = Vec::new();
        for d in &out.detected {
            let c = &sim.world().connections()[d.conn.index()];
            let part = |p: PartId| sim.world().parts()[p.index()].name.clone();
            joints.push(format!("{}({} {})", d.kind.name(), part(c.a), part(c.b)));
        }
        lines.push(format!(
            "{name}({}): reward {:+.1}, new joints [{}]",
            args.join(" "),
            out.reward,
            joints.join(", ")
        ));
    }
    lines.push(format!(
        "found {} of {} joints",
        sim.belief().found_count(),
        sim.world().joint_count()
    ));
    Ok(lines)
}

/// Runs `actions` on both simulators and prints the results side by side.
fn compare(title: &str, spec: &ObjectSpec, actions: &[Action]) -> Result<(), Box<dyn Error>> {
    let mut physics = PhysicsSim::new(spec, PhysicsConfig::with_seed(1));
    let mut symbolic = SymbolicSim::new(spec, WorldOptions::default());
    let world = physics.world();
    let parts: Vec<String> = world
        .parts()
        .iter()
        .map(|p| format!("{}:{:?}", p.name, p.role))
        .collect();
    println!("== {title}: parts [{}]", parts.join(" "));
    let start = std::time::Instant::now();
    let p = run(&mut physics, actions)?;
    let ms = start.elapsed().as_secs_f64() * 1e3 / actions.len() as f64;
    let s = run(&mut symbolic, actions)?;
    for (a, b) in p.iter().zip(&s) {
        println!("  physics:  {a}");
        if a != b {
            println!("  symbolic: {b}");
        }
    }
    println!("  (physics {ms:.1} ms per action; symbolic lines shown only where they differ)\n");
    Ok(())
}

fn main() -> Result<(), Box<dyn Error>> {
    // The chain: L1 … L4, prismatic joint between L1 (yellow) and L2 (red),
    // revolute joint between L3 and L4.
    let chain: ObjectSpec = ChainSpec::with_default_colours(vec![Size::Big; 4], 1)?.into();
    let l = |i: u32| PartId(i - 1);
    let actions = [
        // Locked: the revolute joint has not been turned yet.
        Action::binary(ActionKind::PullAway, l(2), l(1))?,
        Action::unary(ActionKind::PushForward, l(4))?,
        Action::binary(ActionKind::PullAway, l(2), l(1))?,
    ];
    compare("chain", &chain, &actions)?;

    // The cupboard: a left-hinged door with a lever handle, and a drawer.
    let cupboard: ObjectSpec = FurnitureSpec::new(vec![
        Element::door(HingeSide::Left, DoorMechanism::Lever, Colour::Red),
        Element::drawer(DrawerHandle::HorizontalBar, Colour::Green),
    ])?
    .into();
    // Find the parts by role: the lever, the door, the drawer's handle.
    let world = SymbolicSim::new(&cupboard, WorldOptions::default());
    let parts = world.world().parts();
    let find = |role: Role, handle: Option<HandleKind>, element: u32| {
        parts
            .iter()
            .find(|p| {
                p.role == role
                    && p.element == Some(element)
                    && (handle.is_none() || p.handle == handle)
            })
            .map(|p| p.id)
            .ok_or("cupboard part not found")
    };
    let lever = find(Role::Handle, Some(HandleKind::Lever), 0)?;
    let door = find(Role::Plane, None, 0)?;
    let drawer = find(Role::Handle, None, 1)?;
    let actions = [
        // The door does not open before the lever is pushed down.
        Action::binary(ActionKind::PullAway, lever, door)?,
        Action::unary(ActionKind::PushDown, lever)?,
        Action::binary(ActionKind::PullAway, lever, door)?,
        Action::unary(ActionKind::PushBackward, drawer)?,
    ];
    compare("cupboard", &cupboard, &actions)?;
    Ok(())
}
