// Small DOM helpers shared by the kiosk's modules.

/** A new element with its text and class. */
export function h(tag, text = '', className = '') {
  const e = document.createElement(tag);
  if (text) e.textContent = text;
  if (className) e.className = className;
  return e;
}

/** Whether the visitor asked their system for less motion (animations then jump to their end). */
export function reducedMotion() {
  return matchMedia('(prefers-reduced-motion: reduce)').matches;
}
