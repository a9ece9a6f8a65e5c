//! A room with a window in Bevy, with airlight's beams: sunlight through the barred window, a
//! spot over the table and a point light in a corner (`scenes/room.toml`, drawn by Bevy's own
//! shading), and three meshes moving through the beams. Fly with W A S D, Q and E (shift to
//! run), look by dragging with the left mouse button; 1, 2, 3 switch the preset (interactive,
//! high, exact), 4 a 16-step ray march.
//!
//! ```text
//! cargo run -p airlight-bevy --example room
//! ```
//!
//! With `AIRLIGHT_SCREENSHOT=path.png` it saves the window once `AIRLIGHT_SCREENSHOT_AFTER_S`
//! seconds (default 20) have passed and exits; `AIRLIGHT_WINDOW=960x540` sets the window's size.
//! `docs/images/bevy-room.png` was made so, under Xvfb on lavapipe:
//!
//! ```text
//! AIRLIGHT_WINDOW=960x540 AIRLIGHT_SCREENSHOT=docs/images/bevy-room.png \
//!   xvfb-run -a -s "-screen 0 960x540x24" cargo run -p airlight-bevy --example room
//! ```

use airlight_bevy::scene::{spawn, Surfaces};
use airlight_bevy::{Airlight, AirlightPlugin, Method, Quality};
use bevy::camera_controller::free_camera::{FreeCamera, FreeCameraPlugin};
use bevy::core_pipeline::tonemapping::Tonemapping;
use bevy::prelude::*;
use bevy::render::view::screenshot::{save_to_disk, Screenshot};

/// A mesh that moves: around a centre (m) at a radius (m) and angular speed (rad/s), bobbing.
#[derive(Component)]
struct Orbit {
    centre: Vec3,
    radius: f32,
    speed: f32,
    bob: f32,
}

fn main() {
    App::new()
        .add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "airlight in Bevy: a room with a window".into(),
                resolution: window_size().into(),
                ..default()
            }),
            ..default()
        }))
        .add_plugins((AirlightPlugin, FreeCameraPlugin))
        .insert_resource(GlobalAmbientLight::NONE)
        .add_systems(Startup, setup)
        .add_systems(Update, (orbit, keys, screenshot))
        .run();
}

/// The window's size: `AIRLIGHT_WINDOW=WIDTHxHEIGHT`, or 1280x720.
fn window_size() -> (u32, u32) {
    std::env::var("AIRLIGHT_WINDOW")
        .ok()
        .and_then(|s| {
            let (w, h) = s.split_once('x')?;
            Some((w.parse().ok()?, h.parse().ok()?))
        })
        .unwrap_or((1280, 720))
}

fn setup(mut commands: Commands, mut meshes: ResMut<Assets<Mesh>>, mut materials: ResMut<Assets<StandardMaterial>>) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/room.toml");
    let scene = airlight_core::scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let camera = spawn(&mut commands, &mut meshes, &mut materials, &scene, Surfaces::Lit).unwrap();
    commands.entity(camera).insert((Tonemapping::AcesFitted, FreeCamera { walk_speed: 2.0, run_speed: 6.0, ..default() }));
    let grey = materials.add(StandardMaterial { base_color: Color::srgb(0.7, 0.7, 0.72), ..default() });
    let moving = [
        (Mesh::from(Cuboid::new(0.3, 0.3, 0.3)), Orbit { centre: Vec3::new(0.8, 1.7, -1.2), radius: 0.45, speed: 0.9, bob: 0.15 }),
        (Mesh::from(Sphere::new(0.18)), Orbit { centre: Vec3::new(-2.6, 1.5, 0.2), radius: 0.6, speed: -0.6, bob: 0.3 }),
        (Mesh::from(Torus::new(0.12, 0.3)), Orbit { centre: Vec3::new(1.5, 2.0, 1.5), radius: 0.8, speed: 0.4, bob: 0.2 }),
    ];
    for (mesh, orbit) in moving {
        commands.spawn((Mesh3d(meshes.add(mesh)), MeshMaterial3d(grey.clone()), Transform::from_translation(orbit.centre), orbit));
    }
}

fn orbit(time: Res<Time>, mut movers: Query<(&Orbit, &mut Transform)>) {
    let t = time.elapsed_secs();
    for (o, mut tf) in &mut movers {
        let a = o.speed * t;
        tf.translation = o.centre + Vec3::new(o.radius * a.cos(), o.bob * (2.0 * a).sin(), o.radius * a.sin());
        tf.rotation = Quat::from_rotation_y(a) * Quat::from_rotation_x(0.7 * a);
    }
}

fn keys(input: Res<ButtonInput<KeyCode>>, mut cameras: Query<&mut Airlight>) {
    let choice = [
        (KeyCode::Digit1, Quality::Interactive, Method::Dobashi2002),
        (KeyCode::Digit2, Quality::High, Method::Dobashi2002),
        (KeyCode::Digit3, Quality::Exact, Method::Dobashi2002),
        (KeyCode::Digit4, Quality::Interactive, Method::Raymarch { steps: 16 }),
    ];
    for (key, quality, method) in choice {
        if input.just_pressed(key) {
            for mut a in &mut cameras {
                *a = Airlight { quality, method };
            }
        }
    }
}

/// With `AIRLIGHT_SCREENSHOT`, the window saved once the frames are steady (a few seconds on
/// lavapipe while Bevy compiles its pipelines), then the app quits.
fn screenshot(mut commands: Commands, time: Res<Time>, mut frames: Local<u32>, mut exit: MessageWriter<AppExit>) {
    let Ok(path) = std::env::var("AIRLIGHT_SCREENSHOT") else { return };
    *frames += 1;
    let wait: f32 = std::env::var("AIRLIGHT_SCREENSHOT_AFTER_S").ok().and_then(|s| s.parse().ok()).unwrap_or(20.0);
    if time.elapsed_secs() > wait && *frames > 3 {
        if *frames < u32::MAX / 2 {
            commands.spawn(Screenshot::primary_window()).observe(save_to_disk(path));
            *frames = u32::MAX / 2;
        } else if *frames > u32::MAX / 2 + 3 {
            exit.write(AppExit::Success);
        }
    }
}
