// The live view: one StreamFrames call drawing into the picture, its frame
// rate and cost, and reconnecting (with backoff) when the stream drops.
import { Code } from "@connectrpc/connect";
import type { MessageInitShape } from "@bufbuild/protobuf";
import { CameraSchema, Encoding, type StreamFramesResponse } from "../../gen/hairsim/v1/hairsim_pb.js";
import { api, callHeaders, describe, isCode } from "./api.js";
import { sleep } from "./dom.js";

export type CameraInit = MessageInitShape<typeof CameraSchema>;
export const frameWidth = 640;
export const frameHeight = 480;
const fps = 15;

export interface LiveEvents {
  frame(jpeg: Blob, m: StreamFramesResponse, rate: { fps: number; ms: number }): void;
  trouble(message: string, fatal: boolean, error: unknown): void;
}

export class LiveView {
  private abort?: AbortController;
  private arrivals: number[] = [];  // ms, the last two seconds

  constructor(private events: LiveEvents) {}

  start(name: string, camera: CameraInit) {
    this.stop();
    const ac = new AbortController();
    this.abort = ac;
    void this.run(name, camera, ac.signal);
  }

  stop() {
    this.abort?.abort();
    this.abort = undefined;
  }

  private async run(name: string, camera: CameraInit, signal: AbortSignal) {
    let backoff = 250;
    while (!signal.aborted) {
      try {
        const stream = api.streamFrames(
          { name, options: { camera, width: frameWidth, height: frameHeight, encoding: Encoding.JPEG, quality: 85 }, fps },
          { signal, headers: callHeaders(name) },
        );
        for await (const m of stream) {
          backoff = 250;
          this.show(m);
        }
      } catch (e) {
        if (signal.aborted) return;
        // A stream of the session that has not yet ended (a camera change,
        // a reload) holds it for a moment: wait, quietly.
        if (isCode(e, Code.FailedPrecondition)) {
          await sleep(backoff, signal);
          backoff = Math.min(2 * backoff, 2000);
          continue;
        }
        const fatal = [Code.NotFound, Code.PermissionDenied, Code.Unauthenticated, Code.InvalidArgument]
          .some((c) => isCode(e, c));
        this.events.trouble(describe(e), fatal, e);
        if (fatal) return;
        await sleep(backoff, signal);
        backoff = Math.min(2 * backoff, 8000);
      }
    }
  }

  private show(m: StreamFramesResponse) {
    const img = m.image;
    if (!img) return;
    const now = performance.now();
    this.arrivals.push(now);
    while (this.arrivals.length > 0 && now - this.arrivals[0] > 2000) this.arrivals.shift();
    const span = (now - this.arrivals[0]) / 1000;
    const rate = {
      fps: span > 0 ? (this.arrivals.length - 1) / span : 0,
      ms: (img.timings?.geometryMs ?? 0) + (img.timings?.renderMs ?? 0) + (img.timings?.encodeMs ?? 0),
    };
    this.events.frame(new Blob([img.image as BlobPart], { type: "image/jpeg" }), m, rate);
  }
}
