//! The rigid bodies' ParaView files: each surface where the body is at the
//! time, read back as `granmpm plot` reads it.

use granmpm_grid::Grid;
use granmpm_io::{bodies_vtp, body_outlines, read_outlines};
use granmpm_math::Vector;
use granmpm_solver::rigid_body::{Motion, Schedule, Shape, Surface};
use granmpm_solver::RigidBody;

fn body<const D: usize>(shape: Shape<D>, motion: Motion<D>) -> RigidBody<D> {
    RigidBody {
        surface: Surface {
            shape,
            hollow: false,
        },
        motion,
        friction: 0.0,
    }
}

/// A drum (a ball of radius 0.1 about the origin) turning at 2 rad/s is
/// drawn at t = 0.3 s as a closed ring of 65 points on its circle (to
/// round-off: the points are printed in their shortest exact form), its
/// first point turned by 0.6 rad from the x axis.
#[test]
fn a_turning_drum_is_drawn_as_its_circle_turned_by_its_angle() {
    let mut motion = Motion::fixed(Vector::zeros());
    motion.angular_velocity = Schedule::constant(2.0);
    let drum = body(Shape::Ball { radius: 0.1 }, motion);
    let grid = Grid::new(Vector::new([-0.12, -0.12]), 0.01, [24, 24]).unwrap();
    let outlines = read_outlines(&bodies_vtp(&[drum], &grid, 0.3)).unwrap();
    assert_eq!(outlines.len(), 1);
    let (b, ring) = &outlines[0];
    assert_eq!((*b, ring.len()), (0, 65));
    assert_eq!(ring[0], ring[64], "the ring is closed");
    for x in ring {
        assert!(
            (x[0].hypot(x[1]) - 0.1).abs() < 1e-15,
            "{x:?} off the circle"
        );
    }
    assert!((ring[0][1].atan2(ring[0][0]) - 0.6).abs() < 1e-14);
}

/// A floor inclined at 30 degrees through the grid's centre is drawn as its
/// line clipped to the grid's box: both ends on the box's edges, and the
/// line's direction the plane's; a plane that misses the grid is not drawn.
#[test]
fn a_half_space_is_drawn_as_its_line_inside_the_grid() {
    let grid = Grid::new(Vector::new([0.0, 0.0]), 0.1, [10, 6]).unwrap();
    let a = 30.0_f64.to_radians();
    let normal = Vector::new([-a.sin(), a.cos()]);
    let plane = body(
        Shape::HalfSpace { normal },
        Motion::fixed(Vector::new([0.5, 0.3])),
    );
    let outlines = read_outlines(&bodies_vtp(&[plane], &grid, 0.0)).unwrap();
    assert_eq!(outlines.len(), 1);
    let ends = &outlines[0].1;
    assert_eq!(ends.len(), 2);
    for x in ends {
        // On the box's edge (x = 0 or 1, or y = 0 or 0.6), to round-off.
        let edge = [x[0], 1.0 - x[0], x[1], 0.6 - x[1]]
            .iter()
            .fold(f64::INFINITY, |m, d| m.min(d.abs()));
        assert!(edge < 1e-12, "{x:?} is not on the grid's edge");
        assert!(((x[0] - 0.5) * normal[0] + (x[1] - 0.3) * normal[1]).abs() < 1e-12);
    }
    let away = body(
        Shape::HalfSpace { normal },
        Motion::fixed(Vector::new([5.0, -3.0])),
    );
    let outlines = read_outlines(&bodies_vtp(&[away], &grid, 0.0)).unwrap();
    assert!(outlines.is_empty(), "{outlines:?}");
}

/// A 3D box moving at (1, 0, 0) is drawn at t = 0.5 s as 12 triangles with
/// every corner at its half-lengths from its centre, moved by 0.5 m; a 2D
/// polygon and a box beside it are two closed outlines, bodies 0 and 1.
#[test]
fn boxes_and_polygons_are_drawn_where_they_are() {
    let mut motion = Motion::fixed(Vector::new([0.0, 0.0, 0.0]));
    motion.velocity = Schedule::constant(Vector::new([1.0, 0.0, 0.0]));
    let half = [0.1, 0.2, 0.3];
    let cube = body(
        Shape::Box {
            half_lengths: Vector::new(half),
        },
        motion,
    );
    let grid = Grid::new(Vector::new([-1.0; 3]), 0.1, [20; 3]).unwrap();
    let cube = [cube];
    let triangles = read_outlines(&bodies_vtp(&cube, &grid, 0.5)).unwrap();
    // The outlines without the file are the file's, to the bit (the file's
    // numbers are written shortest round-trip).
    assert_eq!(body_outlines(&cube, &grid, 0.5), triangles);
    assert_eq!(triangles.len(), 12);
    for (_, t) in &triangles {
        assert_eq!(t.len(), 3);
        for x in t {
            let centred = [x[0] - 0.5, x[1], x[2]];
            for a in 0..3 {
                assert!((centred[a].abs() - half[a]).abs() < 1e-15, "{x:?}");
            }
        }
    }
    let triangle = body(
        Shape::Polygon {
            vertices: vec![
                Vector::new([0.0, 0.0]),
                Vector::new([0.2, 0.0]),
                Vector::new([0.0, 0.1]),
            ],
        },
        Motion::fixed(Vector::new([0.1, 0.1])),
    );
    let square = body(
        Shape::Box {
            half_lengths: Vector::new([0.05, 0.05]),
        },
        Motion::fixed(Vector::new([0.5, 0.5])),
    );
    let grid = Grid::new(Vector::new([0.0, 0.0]), 0.1, [10, 10]).unwrap();
    let both = [triangle, square];
    let outlines = read_outlines(&bodies_vtp(&both, &grid, 0.0)).unwrap();
    assert_eq!(body_outlines(&both, &grid, 0.0), outlines);
    assert_eq!(outlines.len(), 2);
    assert_eq!(outlines[0].0, 0);
    assert_eq!(outlines[0].1[0], [0.1, 0.1, 0.0]);
    assert_eq!(outlines[0].1.len(), 4);
    assert_eq!(outlines[1].0, 1);
    assert_eq!(outlines[1].1[0], [0.45, 0.45, 0.0]);
    assert_eq!(outlines[1].1.len(), 5);
}

/// A triangle mesh (a tetrahedron) is drawn as its own triangles, where
/// the body is.
#[test]
fn a_mesh_is_drawn_as_its_triangles() {
    let v = [
        [0.0, 0.0, 0.0],
        [0.1, 0.0, 0.0],
        [0.0, 0.1, 0.0],
        [0.0, 0.0, 0.1],
    ]
    .map(Vector::new);
    let triangles = vec![
        [v[0], v[2], v[1]],
        [v[0], v[1], v[3]],
        [v[0], v[3], v[2]],
        [v[1], v[2], v[3]],
    ];
    let tetrahedron = body(
        Shape::mesh(triangles.clone()),
        Motion::fixed(Vector::new([0.2, 0.0, 0.0])),
    );
    let grid = Grid::new(Vector::new([-1.0; 3]), 0.1, [20; 3]).unwrap();
    let drawn = read_outlines(&bodies_vtp(&[tetrahedron], &grid, 0.0)).unwrap();
    assert_eq!(drawn.len(), 4);
    for ((_, d), t) in drawn.iter().zip(&triangles) {
        for (x, y) in d.iter().zip(t) {
            assert_eq!(*x, [y[0] + 0.2, y[1], y[2]]);
        }
    }
}
