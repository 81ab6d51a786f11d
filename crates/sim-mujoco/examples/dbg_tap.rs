use sim_mujoco::demonstrator::TapTeacher;
use sim_mujoco::tapping::{TappingWorld, default_model_path};
fn main() {
    let world = TappingWorld::load(&default_model_path()).unwrap();
    let t = TapTeacher { rest_tolerance: 10.0, ..TapTeacher::default() };
    let d = t.demonstrate(&world, 0).unwrap();
    for r in d.recording.iter().step_by(25) {
        println!("{:.2} q={:?} tgt={:?} skin={:.2} tip={:.2}", r.time, r.joints.map(|x| (x*100.0).round()/100.0), r.target.map(|x| (x*100.0).round()/100.0), r.skin, r.fingertip);
    }
    println!("contacts {:?}", d.contacts);
}
