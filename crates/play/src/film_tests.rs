//! The film of the toy scene: what is written rebuilds every kept frame, the trace is written as
//! its shift, the border kept, the frames thinned past the limit, and the same inputs give the
//! same bytes.

use serde_json::Value;
use tsl_assist::{LiveInput, LiveScene};

use super::*;
use crate::test_scene::toy;

/// A film of `steps` steps of the toy, z turning slowly.
fn filmed(steps: usize) -> Film {
    let mut scene = toy();
    let mut film = Film::new(&scene);
    for k in 0..steps {
        let z = vec![(k as f64 * 0.01).cos(), (k as f64 * 0.01).sin()];
        (&mut scene as &mut dyn LiveScene).apply(&LiveInput::Step { z: z.clone() }).unwrap();
        film.capture(&scene, &z);
    }
    film
}

#[test]
fn a_film_rebuilds_each_frame_and_writes_the_trace_as_its_shift() {
    let film = filmed(50);
    let written: Value = serde_json::from_str(&film.to_json()).unwrap();
    let frames = written["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 51, "the start and every step");
    assert_eq!(written["frame_s"], 0.01);
    let captured: Vec<Value> = film.frames.iter().map(|(_, f)| serde_json::from_str(f).unwrap()).collect();
    let mut shapes = frames[0]["shapes"].as_array().unwrap().clone();
    for (k, f) in frames.iter().enumerate().skip(1) {
        shapes = rebuild(f["shapes"].as_array().unwrap(), &shapes);
        assert_eq!(Value::Array(shapes.clone()), captured[k]["shapes"], "frame {k}");
    }
    let late = frames[40]["shapes"].as_array().unwrap();
    assert_eq!(late[1], serde_json::json!({ "keep": 1 }), "the border is kept");
    assert_eq!(late[2]["drop"], 1, "the full trace lost its first point");
    assert_eq!(late[2]["append"].as_array().unwrap().len(), 1, "and gained one");
    let held = [(0.39f64).cos(), (0.39f64).sin()];
    assert_eq!(frames[40]["numbers"][0], format!("z {held:?}"), "the panel with the z held at step 40");
}

#[test]
fn a_long_film_is_thinned_to_the_limit_and_the_same_inputs_give_the_same_bytes() {
    let film = filmed(3000);
    assert!(film.frames.len() <= MAX_FRAMES, "{}", film.frames.len());
    assert_eq!(film.stride, 4);
    assert!(film.frames.iter().all(|(tick, _)| tick % 4 == 0));
    assert_eq!(film.frames.len(), 751, "ticks 0, 4, ..., 3000");
    let written: Value = serde_json::from_str(&film.to_json()).unwrap();
    assert_eq!(written["frame_s"], 0.04);
    assert_eq!(film.to_json(), filmed(3000).to_json());
}
