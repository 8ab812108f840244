// Small DOM helpers the views share: element lookup, SVG element creation and the toast.

const SVG_NS = 'http://www.w3.org/2000/svg';

export const $ = (id) => document.getElementById(id);

// Creates an SVG element with attributes `attrs`, appended to `parent` when given.
export function svgElement(tag, attrs, parent) {
  const node = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs || {})) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

let toastTimer = 0;

// Shows `message` at the bottom of the page for a moment (longer, and red, for an error).
export function toast(message, isError) {
  const el = $('toast');
  el.textContent = message;
  el.classList.toggle('error', !!isError);
  el.classList.add('show');
  clearTimeout(toastTimer);
  toastTimer = setTimeout(() => el.classList.remove('show'), isError ? 6000 : 2200);
}
