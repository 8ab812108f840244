// The editor's one state store: the data every view reads, and change notification by topic, so that a
// change redraws only the views that depend on it (a frame step does not rebuild the panels).

// What changed. A view subscribes to the topics it reads; whoever changes the state notifies them.
export const Topic = Object.freeze({
  FRAME: 'frame',        // state.frame
  KEYS: 'keys',          // which frames are keyframes, which landmarks each one places; the camera tilt
  POSE: 'pose',          // a placed landmark moved (dragging)
  EXCLUDE: 'exclude',    // state.exclude
  RESULT: 'result',      // state.result, suggested, hasBvh (a tracking run finished)
  SELECTED: 'selected',  // state.selected
  LAYERS: 'layers',      // state.showResult, state.showOutlines
  LAYOUT: 'layout',      // the size of the frame on screen
  SAVE: 'save',          // state.dirty, state.saveStatus
  PLAY: 'play',          // state.playing
  TRACK: 'track',        // state.tracking, state.trackStatus, state.trackMode
});

export const ALL_TOPICS = Object.freeze(Object.values(Topic));

// The editor's data. Pixel coordinates follow CONTRACT.md: origin at the centre of the top-left pixel.
export function createEditorState() {
  return {
    info: null,            // /api/info
    frame: 0,
    keyframes: new Map(),  // frame -> {name: [x, y]}
    depth: new Map(),      // frame -> keys.json's depth hints {part: "toward" | "away"}, kept as loaded
    exclude: new Set(),    // part names
    camera: null,          // keys.json "camera", kept as loaded
    cameraTilt: null,      // keys.json "camera_tilt" {pitch_deg, roll_deg}: loaded, or set in the Floor panel
    resultTilt: null,      // the camera's tilt in the last result (floor.js tiltOfResult)
    result: null,          // Map frame -> {joints, residual, confidence, visible}
    resultRun: 0,
    suggested: [],         // frames where another keyframe would help
    hasBvh: false,
    dirty: false,          // edits not yet in keys.json
    saveStatus: 'saved',   // saved | dirty | restored (dirty, from an autosave) | new (no keys.json yet)
    selected: null,        // landmark name
    showResult: true,
    showOutlines: true,
    playing: false,
    tracking: false,
    trackStatus: null,     // the last /api/track answer
    trackMode: '3d',       // planar | 3d: how Track runs (`vmocap track --mode`; 3d its default)
    resultDepth: new Map(),  // frame -> {sides, guesses}: the last 3D result's keyframe_depth (depth.js)
    resultSideDoubts: new Map(),  // frame -> ["arms", "legs"]: the last result's keyframe_side_doubts
  };
}

// Holds the state and the views subscribed to its topics. Notification is synchronous: when notify()
// returns, every affected view has redrawn.
export class Store {
  constructor(state) {
    this.state = state;
    this.views = [];
    this.renders = new Map();  // view name -> how many times it has redrawn (for tests and debugging)
  }

  // Calls `render(state, changed)` (changed: a Set of topics) after each notify() naming one of `topics`.
  // Returns a function that unsubscribes.
  subscribe(name, topics, render) {
    for (const t of topics) {
      if (!ALL_TOPICS.includes(t)) throw new Error(`view ${name}: unknown topic ${t}`);
    }
    const view = {name, topics: new Set(topics), render};
    this.views.push(view);
    this.renders.set(name, 0);
    return () => { this.views = this.views.filter((v) => v !== view); };
  }

  // Tells the views that `topics` changed: each view that reads one of them redraws once, in the order
  // the views subscribed.
  notify(...topics) {
    for (const t of topics) {
      if (!ALL_TOPICS.includes(t)) throw new Error(`unknown topic ${t}`);
    }
    const changed = new Set(topics);
    for (const view of [...this.views]) {
      if (![...changed].some((t) => view.topics.has(t))) continue;
      this.renders.set(view.name, this.renders.get(view.name) + 1);
      view.render(this.state, changed);
    }
  }
}

// True when `changed` (a notify()'s Set) holds nothing but `topic`.
export function onlyChanged(changed, topic) {
  return changed.size === 1 && changed.has(topic);
}
