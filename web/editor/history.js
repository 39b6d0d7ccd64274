// Undo and redo over whole document texts. A collection is a few hundred
// kilobytes at most, so keeping each state is simpler and safer than
// inverting edits. Typing in one field within MERGE_MS is one step, not one
// per key.

export const MERGE_MS = 1500;
const LIMIT = 500; // steps kept; the oldest go first

export class History {
  /** text: the document as opened. */
  constructor(text) {
    this.states = [{ text, label: 'open' }];
    this.at = 0;
  }

  get text() {
    return this.states[this.at].text;
  }

  /** Record `text` as the next state (labelled for the undo button); `key` and `time` merge typing in one field. */
  push(text, label, { key = null, time = 0 } = {}) {
    if (text === this.text) return false;
    const last = this.states[this.at];
    this.states.length = this.at + 1; // a new edit drops what could have been redone
    if (key && last.key === key && time - last.time < MERGE_MS && this.at > 0) {
      this.states[this.at] = { text, label, key, time };
      return true;
    }
    this.states.push({ text, label, key, time });
    if (this.states.length > LIMIT) this.states.shift();
    this.at = this.states.length - 1;
    return true;
  }

  /** The label of the step undo would take back, or null. */
  get undoLabel() {
    return this.at > 0 ? this.states[this.at].label : null;
  }

  get redoLabel() {
    return this.at < this.states.length - 1 ? this.states[this.at + 1].label : null;
  }

  undo() {
    if (this.at > 0) this.at -= 1;
    return this.text;
  }

  redo() {
    if (this.at < this.states.length - 1) this.at += 1;
    return this.text;
  }

  /** Start over from `text` (a reload from disk): nothing to undo. */
  reset(text) {
    this.states = [{ text, label: 'open' }];
    this.at = 0;
  }
}
