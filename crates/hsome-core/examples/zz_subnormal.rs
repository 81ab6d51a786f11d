#![allow(clippy::unwrap_used, missing_docs)]
use hsome_core::Hierarchy;
#[path = "../tests/common/paper.rs"]
#[allow(dead_code)]
mod paper;
fn main() {
    let set = paper::tapping_set();
    let config = paper::tapping_config();
    let h = Hierarchy::train(&config, &set).unwrap();
    let v: serde_json::Value = serde_json::from_str(&h.to_json_string()).unwrap();
    let w = &v["bottom"]["weights"];
    let (mut sub, mut zero, mut tiny, mut total) = (0, 0, 0, 0);
    for row in w.as_array().unwrap() {
        for x in row.as_array().unwrap() {
            let x = x.as_f64().unwrap();
            total += 1;
            if x == 0.0 { zero += 1 } else if x.abs() < f64::MIN_POSITIVE { sub += 1 } else if x.abs() < 1e-150 { tiny += 1 }
        }
    }
    println!("scaled: total {total} zero {zero} subnormal {sub} tiny(<1e-150) {tiny}");
}
