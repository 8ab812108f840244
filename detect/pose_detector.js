// MediaPipe Pose (the npm package @mediapipe/pose, loaded by the page as pose/pose.js) on RGBA frames,
// returning its raw 33 image and world landmarks. Shared by vmocap detect's page (detect.js).
//
// The model runs on the CPU (XNNPACK in WebAssembly: `useCpuInference`); only MediaPipe's image
// conversion uses WebGL, which headless chromium without a GPU provides in software (SwiftShader).
// Inference on SwiftShader's WebGL instead is 10-40 times slower.

/** Model names as vmocap's --model gives them, and MediaPipe's modelComplexity for each. */
export const MODEL_COMPLEXITY = Object.freeze({lite: 0, full: 1, heavy: 2});

/**
 * Returns a detector for `width` x `height` frames.
 * @param {object} options
 *   model: "lite" | "full" | "heavy";
 *   packageBase: URL prefix of the package's files (e.g. "pose/");
 *   video: true for a sequence of frames (MediaPipe tracks the person from frame to frame and smooths
 *     the landmarks over time, by the timestamps given to detect), false for unrelated images.
 */
export async function createPoseDetector({model, packageBase, width, height, video}) {
  if (!(model in MODEL_COMPLEXITY)) throw new Error(`unknown model ${model}`);
  const canvas = document.createElement('canvas');
  canvas.width = width;
  canvas.height = height;
  const context = canvas.getContext('2d');
  // eslint-disable-next-line no-undef
  const pose = new Pose({locateFile: (file) => packageBase + file});
  pose.setOptions({
    modelComplexity: MODEL_COMPLEXITY[model],
    smoothLandmarks: video,
    enableSegmentation: false,
    selfieMode: false,
    minDetectionConfidence: 0.5,
    minTrackingConfidence: 0.5,
    useCpuInference: true,
  });
  let latest = null;
  pose.onResults((results) => {
    latest = results;
  });
  await pose.initialize();
  return {
    /**
     * Detects the pose in one frame.
     * @param {Uint8ClampedArray} rgba width * height * 4 bytes, rows top to bottom.
     * @param {number} timestampMs the frame's time, strictly increasing within a video.
     * @returns {Promise<{image: number[][], world: number[][]} | null>} null when no person is found;
     *   image: 33 x [x, y, z, visibility] with x, y normalised to the image (0..1 across its width and
     *   height, from its left and top edges); world: 33 x [x, y, z, visibility] in metres.
     */
    async detect(rgba, timestampMs) {
      context.putImageData(new ImageData(rgba, width, height), 0, 0);
      latest = null;
      await pose.send({image: canvas}, timestampMs);
      if (!latest || !latest.poseLandmarks || !latest.poseWorldLandmarks) return null;
      const rows = (list) => list.map((p) => [p.x, p.y, p.z, p.visibility ?? 0]);
      return {image: rows(latest.poseLandmarks), world: rows(latest.poseWorldLandmarks)};
    },
    close: () => pose.close(),
  };
}
