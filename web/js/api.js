// The editor server's HTTP API: one function per call, each resolving to the parsed JSON body or throwing
// the server's error message. The page talks to nothing but its own server.

export async function api(method, path, body) {
  const options = {method, headers: {}};
  if (body !== undefined) {
    options.headers['Content-Type'] = 'application/json';
    options.body = JSON.stringify(body);
  }
  const response = await fetch(path, options);
  let data = null;
  try { data = await response.json(); } catch (e) { data = null; }
  if (!response.ok) throw new Error((data && data.error) || `${method} ${path}: HTTP ${response.status}`);
  return data;
}

// The JPEG of frame `f` at the video's resolution.
export const frameUrl = (f) => `/api/frame/${f}.jpg`;

// The video, the body model's names and drawing data: {video, width, height, fps, num_frames, landmarks, ...}.
export const getInfo = () => api('GET', '/api/info');
// {keys, autosave, path}: keys.json as on disk (null when absent), an earlier session's autosave (or null).
export const getKeys = () => api('GET', '/api/keys');
// Writes keys.json (the previous file kept as .bak); resolves to {keyframes, path}.
export const putKeys = (doc) => api('PUT', '/api/keys', doc);
export const putAutosave = (doc) => api('PUT', '/api/autosave', doc);
export const deleteAutosave = () => api('DELETE', '/api/autosave');
// Starts tracking over the keyframes of `doc` on the server, in `mode` (planar | 3d; default planar).
export const postTrack = (doc, mode) => api('POST', `/api/track${mode ? `?mode=${mode}` : ''}`, doc);
// The tracking job: {state: idle|running|done|failed, progress, stage, message, has_result}.
export const getTrack = () => api('GET', '/api/track');
// The last tracking result: {run, result (result.json), suggested, summary, has_bvh}.
export const getResult = () => api('GET', '/api/result');

// Writes the autosave while the page unloads (a keepalive request the browser finishes on its own).
export function putAutosaveOnUnload(doc) {
  fetch('/api/autosave', {method: 'PUT', keepalive: true, headers: {'Content-Type': 'application/json'},
                          body: JSON.stringify(doc)}).catch(() => {});
}
