// Keeps deck.gl from spinning requestAnimationFrame while nothing changes. deck's animation
// loop asks for a frame after every frame; this frame provider passes the request on only
// while deck has something to do (a redraw, a layer update, a pending hover pick) or for a
// short while after wake() (new data, a pointer or wheel event, a resize); otherwise it
// parks the callback until the next wake().
export function idleFrames(deck, { linger = 250 } = {}) {
  let pending = null;
  let raf = null;
  let until = performance.now() + 3000; // device creation and the first frames
  let ids = 0;
  const busy = () => {
    if (performance.now() < until) return true;
    if (!deck.layerManager) return true; // not initialised yet
    return Boolean(deck.needsRedraw({ clearRedrawFlags: false }) || deck.layerManager.needsUpdate?.() || deck._pickRequest?.event);
  };
  const run = (time) => {
    raf = null;
    const cb = pending;
    pending = null;
    cb?.(time);
  };
  const provider = {
    requestAnimationFrame(cb) {
      pending = cb;
      if (raf === null && busy()) raf = requestAnimationFrame(run);
      return ++ids;
    },
    cancelAnimationFrame() {
      pending = null;
      if (raf !== null) cancelAnimationFrame(raf);
      raf = null;
    },
  };
  const loop = deck.animationLoop;
  const supported = Boolean(loop?.setProps);
  if (supported) loop.setProps({ animationFrameProvider: provider });
  return {
    supported,
    get parked() {
      return supported && raf === null;
    },
    wake(ms = linger) {
      until = Math.max(until, performance.now() + ms);
      if (pending && raf === null) raf = requestAnimationFrame(run);
    },
    detach() {
      if (raf !== null) cancelAnimationFrame(raf);
      raf = null;
      pending = null;
    },
  };
}
