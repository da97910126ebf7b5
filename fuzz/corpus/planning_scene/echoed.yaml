name: "cell"
world:
  collision_objects:
    -
      header:
        frame_id: "world"
      pose:
        position: {x: 1.0, y: 2.0, z: 0.0}
        orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      id: "shelf"
      primitives:
        - {type: 1, dimensions: [1.0, 0.5, 0.1]}
        - {type: cylinder, dimensions: [1.0, 0.05]}
      primitive_poses:
        - position: {x: 0.0, y: 0.0, z: 0.5}
        - position: {x: 0.4, y: 0.0, z: 0.0}
          orientation: {x: 0, y: 0, z: 0, w: 0}
      meshes:
        - vertices: [{x: 0, y: 0, z: 0}, {x: 1, y: 0, z: 0}, {x: 0, y: 1, z: 0}]
          triangles: [{vertex_indices: [0, 1, 2]}]
      mesh_poses: [{position: {z: 1}}]
      operation: 0
robot_state:
  attached_collision_objects:
    - link_name: tool0
      object:
        id: can
        primitives: [{type: 2, dimensions: [0.03]}]
        primitive_poses: [{}]
fixed_frame_transforms:
  - {header: {frame_id: world}, child_frame_id: table, transform: {translation: {x: 1}}}
