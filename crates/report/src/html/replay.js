// Plays back each recorded session of report.html (a `figure.replay` holding its film as JSON):
// the frames rebuilt from what each shape kept or shifted, drawn as `tsl play --web` draws them.
"use strict";

// A frame's shapes from the written ones and the frame before's.
function rebuildShapes(written, before) {
  return written.map((w, k) => {
    if (w.keep) return before[k];
    if (w.append) return Object.assign({}, before[k], { points: before[k].points.slice(w.drop).concat(w.append) });
    return w;
  });
}

function rebuildFrames(film) {
  let before = null;
  return film.frames.map((written) => {
    const f = Object.assign({}, written);
    if (before && f.shapes) f.shapes = rebuildShapes(f.shapes, before.shapes);
    if (before && f.solid) f.solid = Object.assign({}, f.solid, { shapes: rebuildShapes(f.solid.shapes, before.solid.shapes) });
    before = f;
    return f;
  });
}

for (const figure of document.querySelectorAll("figure.replay")) {
  const film = JSON.parse(figure.querySelector("script[type='application/json']").textContent);
  const frames = rebuildFrames(film);
  const canvas = figure.querySelector("canvas"), ctx = canvas.getContext("2d");
  const button = figure.querySelector("button"), slider = figure.querySelector("input");
  const at = figure.querySelector(".at"), numbers = figure.querySelector(".numbers");
  const camera = sceneCamera();
  turnWithMouse(canvas, camera);
  slider.max = frames.length - 1;
  let index = 0, playing = false, shown = performance.now();
  const show = () => {
    const f = frames[index];
    drawScene(ctx, f, camera, canvas.width, canvas.height);
    slider.value = index;
    at.textContent = `${f.agent} · step ${f.step} · ${(index * film.frame_s).toFixed(1)} s`;
    numbers.textContent = f.numbers.join("\n");
  };
  const play = (on) => {
    playing = on;
    if (on && index === frames.length - 1) index = 0;
    button.textContent = playing ? "Pause" : "Play";
    shown = performance.now();
  };
  button.onclick = () => play(!playing);
  slider.oninput = () => { index = Number(slider.value); play(false); };
  const tick = (now) => {
    if (playing && now - shown >= 1000 * film.frame_s) {
      index = Math.min(index + 1, frames.length - 1);
      shown = now;
      if (index === frames.length - 1) play(false);
    }
    show();
    requestAnimationFrame(tick);
  };
  // What a test reads and drives.
  figure.replay = { frames: frames.length, index: () => index, play };
  requestAnimationFrame(tick);
}
