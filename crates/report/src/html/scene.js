// Draws a tsl scene on a 2-D canvas: a flat picture in its world window, or a solid (3-D) seen by
// a camera that turns about its centre. Shared by `tsl play --web`'s page and report.html's replays.
"use strict";
const SCENE_COLOURS = { yellow: "#ff0", red: "#f33", green: "#3c3", magenta: "#f3f", cyan: "#3ff", white: "#fff",
  gray: "#aaa", dark_gray: "#666", light_red: "#f88", light_green: "#8f8", light_yellow: "#ff8" };

// A camera's start: yaw and pitch (rad) about the solid's centre, distance in its radii.
function sceneCamera() {
  return { yaw: -0.9, pitch: 0.45, distance: 3.0, solid: true };
}

// Strokes or fills one shape, `px` mapping a world point to canvas pixels.
function drawShape(ctx, s, px, scale) {
  const colour = SCENE_COLOURS[s.colour] || "#fff";
  ctx.strokeStyle = colour;
  ctx.fillStyle = colour;
  if (s.kind === "line") {
    ctx.beginPath();
    s.points.forEach((p, i) => { const [x, y] = px(p); if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y); });
    ctx.stroke();
  } else if (s.kind === "points") {
    const r = 3 * devicePixelRatio;
    for (const p of s.points) { const [x, y] = px(p); ctx.fillRect(x - r, y - r, 2 * r, 2 * r); }
  } else if (s.kind === "disc") {
    const [x, y] = px(s.centre);
    ctx.beginPath();
    ctx.arc(x, y, s.radius * scale, 0, 2 * Math.PI);
    ctx.stroke();
  } else if (s.kind === "label") {
    const [x, y] = px(s.at);
    ctx.fillText(s.text, x, y);
  }
}

// A flat picture: `frame.shapes` in the world window `frame.x` by `frame.y`.
function drawPicture(ctx, frame, w, h) {
  const sx = w / (frame.x[1] - frame.x[0]), sy = h / (frame.y[1] - frame.y[0]);
  const px = (p) => [(p[0] - frame.x[0]) * sx, h - (p[1] - frame.y[0]) * sy];
  ctx.font = `${12 * devicePixelRatio}px monospace`;
  for (const s of frame.shapes) drawShape(ctx, s, px, sx);
}

// A solid in perspective from `camera`, z up.
function drawSolid(ctx, solid, camera, w, h) {
  const c = solid.centre, d = camera.distance * solid.radius;
  const eye = [c[0] + d * Math.cos(camera.pitch) * Math.cos(camera.yaw),
    c[1] + d * Math.cos(camera.pitch) * Math.sin(camera.yaw), c[2] + d * Math.sin(camera.pitch)];
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const unit = (a) => { const n = Math.hypot(a[0], a[1], a[2]); return [a[0] / n, a[1] / n, a[2] / n]; };
  const forward = unit(sub(c, eye));
  const right = unit([forward[1], -forward[0], 0]);
  const up = [right[1] * forward[2] - right[2] * forward[1], right[2] * forward[0] - right[0] * forward[2],
    right[0] * forward[1] - right[1] * forward[0]];
  const focal = 0.5 * Math.min(w, h) * d / solid.radius;
  const px = (p) => {
    const v = sub(p, eye), depth = Math.max(1e-6, dot(v, forward));
    return [w / 2 + focal * dot(v, right) / depth, h / 2 - focal * dot(v, up) / depth];
  };
  for (const s of solid.shapes) drawShape(ctx, s, px, focal / d);
}

// A frame (a picture or a solid) on a black canvas.
function drawScene(ctx, frame, camera, w, h) {
  ctx.fillStyle = "#000";
  ctx.fillRect(0, 0, w, h);
  if (!frame) return;
  ctx.lineWidth = 2 * devicePixelRatio;
  if (frame.solid && camera.solid) drawSolid(ctx, frame.solid, camera, w, h);
  else if (frame.shapes) drawPicture(ctx, frame, w, h);
}

// Lets a drag on `canvas` turn `camera` and the wheel move it nearer or farther.
function turnWithMouse(canvas, camera) {
  let from = null;
  canvas.addEventListener("mousedown", (e) => { from = [e.clientX, e.clientY]; });
  window.addEventListener("mouseup", () => { from = null; });
  window.addEventListener("mousemove", (e) => {
    if (!from) return;
    camera.yaw -= (e.clientX - from[0]) * 0.01;
    camera.pitch = Math.max(-0.2, Math.min(1.5, camera.pitch + (e.clientY - from[1]) * 0.01));
    from = [e.clientX, e.clientY];
  });
  canvas.addEventListener("wheel", (e) => {
    camera.distance = Math.max(1.5, Math.min(8, camera.distance * Math.exp(e.deltaY * 0.001)));
    e.preventDefault();
  }, { passive: false });
}
