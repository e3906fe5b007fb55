// Hard constraints in 3D: an obstacle with a 2-entry centre is a vertical
// cylinder, with 3 entries a sphere; a half-plane is a translucent wall.
// (min_distance rings are the 2D view's; in 3D the d_prox shells show closeness.)
import * as THREE from 'three';

export function addConstraints3d(scene, constraints, span) {
  const count = { obstacle: 0, halfplane: 0, min_distance: 0 };
  const material = new THREE.MeshStandardMaterial({ color: 0x777777, transparent: true, opacity: 0.45 });
  for (const c of constraints) {
    if (c.type === 'obstacle' && Array.isArray(c.center) && c.radius > 0) {
      let mesh;
      if (c.center.length >= 3) {
        mesh = new THREE.Mesh(new THREE.SphereGeometry(c.radius, 32, 20), material);
        mesh.position.set(c.center[0], c.center[1], c.center[2]);
      } else {
        const h = 2 * span;
        mesh = new THREE.Mesh(new THREE.CylinderGeometry(c.radius, c.radius, h, 40), material);
        mesh.rotation.x = Math.PI / 2;   // the cylinder's axis along z
        mesh.position.set(c.center[0], c.center[1], h / 2);
      }
      scene.add(mesh);
      count.obstacle++;
    } else if (c.type === 'halfplane' && Array.isArray(c.normal)) {
      const n = new THREE.Vector3(c.normal[0], c.normal[1], c.normal[2] || 0);
      if (!(n.length() > 0)) continue;
      const d = c.offset / n.length();
      n.normalize();
      const wall = new THREE.Mesh(new THREE.PlaneGeometry(4 * span, 4 * span),
        new THREE.MeshBasicMaterial({ color: 0x777777, transparent: true, opacity: 0.18, side: THREE.DoubleSide }));
      wall.lookAt(n);
      wall.position.copy(n.clone().multiplyScalar(d));
      scene.add(wall);
      count.halfplane++;
    } else if (c.type === 'min_distance' && c.distance > 0) {
      count.min_distance++;
    }
  }
  return count;
}
