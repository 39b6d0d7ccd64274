// Timers a test moves by hand: setTimeout, setInterval, their clears, now(),
// and advance(ms), which runs what falls due in order.

export function fakeTimers() {
  let now = 0;
  let id = 0;
  const pending = new Map();
  const add = (fn, ms, repeat) => { pending.set(++id, { at: now + Math.max(0, ms), fn, ms, repeat }); return id; };
  return {
    now: () => now,
    setTimeout: (fn, ms) => add(fn, ms, false), setInterval: (fn, ms) => add(fn, ms, true),
    clearTimeout: (i) => pending.delete(i), clearInterval: (i) => pending.delete(i),
    advance(ms) {
      const end = now + ms;
      for (;;) {
        const next = [...pending.entries()].sort((a, b) => a[1].at - b[1].at)[0];
        if (!next || next[1].at > end) break;
        const [key, t] = next;
        now = t.at;
        if (t.repeat) t.at += t.ms; else pending.delete(key);
        t.fn();
      }
      now = end;
    },
  };
}
