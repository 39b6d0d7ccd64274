// The kiosk's idle watch: after `timeout` seconds without a touch it warns
// with a countdown that any touch cancels; at zero it asks for a reset.

export class IdleWatch {
  /**
   * options: timeout and countdown (s); onWarn(left), onTick(left), onCancel(),
   * onReset(); timers (setTimeout, clearTimeout, setInterval, clearInterval) for tests.
   */
  constructor(options) {
    this.options = options;
    this.timers = options.timers ?? globalThis;
    this.wait = null;
    this.tick = null;
    this.left = 0;
  }

  get warning() {
    return this.tick !== null;
  }

  /** A touch, a key, a wheel: start counting again (and cancel a warning). */
  activity() {
    if (this.warning) {
      this.timers.clearInterval(this.tick);
      this.tick = null;
      this.options.onCancel?.();
    }
    this.restart();
  }

  restart() {
    this.timers.clearTimeout(this.wait);
    this.wait = this.timers.setTimeout(() => this.warn(), this.options.timeout * 1000);
  }

  stop() {
    this.timers.clearTimeout(this.wait);
    this.timers.clearInterval(this.tick);
    this.wait = this.tick = null;
  }

  warn() {
    this.left = this.options.countdown;
    this.options.onWarn?.(this.left);
    this.tick = this.timers.setInterval(() => {
      this.left -= 1;
      this.options.onTick?.(this.left);
      if (this.left <= 0) {
        this.stop();
        this.options.onReset?.();
      }
    }, 1000);
  }
}
