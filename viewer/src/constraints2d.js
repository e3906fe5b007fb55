// Hard constraints of a scenario (issue 12's `constraints:` entries), top
// down: obstacles filled grey, half-planes' infeasible side shaded, and
// min_distance rings (radius distance / 2) around the agents they name.
const names = (c) => (c.agents === 'all' || c.agents === undefined ? null : new Set(c.agents));

// Draws the static ones; returns how many of each type were drawn (test hook).
export function drawConstraints2d(g, view, constraints) {
  const count = { obstacle: 0, halfplane: 0, min_distance: 0 };
  for (const c of constraints) {
    if (c.type === 'obstacle' && Array.isArray(c.center) && c.radius > 0) {
      const [sx, sy] = view.toScreen(c.center[0], c.center[1]);
      g.fillStyle = 'rgba(90,90,90,0.35)'; g.strokeStyle = '#555'; g.lineWidth = 1.5;
      g.beginPath(); g.arc(sx, sy, c.radius * view.scale, 0, 2 * Math.PI); g.fill(); g.stroke();
      count.obstacle++;
    } else if (c.type === 'halfplane' && Array.isArray(c.normal)) {
      const [nx, ny] = c.normal, len = Math.hypot(nx, ny);
      if (!(len > 0)) continue;
      const n = [nx / len, ny / len], d = c.offset / len;
      // The wall n.p = d, and a big polygon on its infeasible side n.p < d.
      const big = 1e4 / Math.max(view.scale, 1e-9) + 1e3;
      const p0 = [n[0] * d, n[1] * d], tdir = [-n[1], n[0]];
      const corners = [[p0[0] + tdir[0] * big, p0[1] + tdir[1] * big], [p0[0] - tdir[0] * big, p0[1] - tdir[1] * big]];
      corners.push([corners[1][0] - n[0] * big, corners[1][1] - n[1] * big], [corners[0][0] - n[0] * big, corners[0][1] - n[1] * big]);
      g.fillStyle = 'rgba(90,90,90,0.2)'; g.beginPath();
      corners.forEach(([x, y], i) => { const [sx, sy] = view.toScreen(x, y); i ? g.lineTo(sx, sy) : g.moveTo(sx, sy); });
      g.closePath(); g.fill();
      g.strokeStyle = '#555'; g.lineWidth = 2; g.beginPath();
      const [ax, ay] = view.toScreen(...corners[0]), [bx, by] = view.toScreen(...corners[1]);
      g.moveTo(ax, ay); g.lineTo(bx, by); g.stroke();
      count.halfplane++;
    } else if (c.type === 'min_distance' && c.distance > 0) {
      count.min_distance++;
    }
  }
  return count;
}

export function drawMinDistanceRings2d(g, view, constraints, layer, poses) {
  for (const c of constraints) {
    if (c.type !== 'min_distance' || !(c.distance > 0)) continue;
    const only = names(c);
    g.lineWidth = 1.2;
    layer.agents.forEach((a, i) => {
      if (only && !only.has(a.name)) return;
      const [sx, sy] = view.toScreen(poses[i][0], poses[i][1]);
      g.strokeStyle = a.color; g.beginPath(); g.arc(sx, sy, (c.distance / 2) * view.scale, 0, 2 * Math.PI); g.stroke();
    });
  }
}
