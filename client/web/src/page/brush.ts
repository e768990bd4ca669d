// What a press on the picture does: spray water or fixative where it
// points (again every 100 ms while held, so holding longer adds more), aim
// the blow dryer there while held, or, with Shift, turn the head.
import { Substance } from "../../gen/hairsim/v1/hairsim_pb.js";
import { api, callHeaders, describe } from "./api.js";
import { coalesced, el } from "./dom.js";
import { frameHeight, frameWidth, type CameraInit } from "./live.js";

export type Tool = "water" | "fixative" | "dryer";
const sprayPeriodMs = 100;

export interface BrushTarget {
  session(): string;
  camera(): CameraInit;
  tool(): Tool;
  radius(): number;    // m
  strength(): number;  // [0, 1]
  error(message: string): void;
}

// The head's turn, radians: yaw about the vertical, then pitch, sent as
// q = q_yaw * q_pitch in axis-angle form.
export class HeadTurn {
  yaw = 0;
  pitch = 0;
  private readonly send: () => void;

  constructor(session: () => string) {
    this.send = coalesced(async () => {
      const cy = Math.cos(this.yaw / 2), sy = Math.sin(this.yaw / 2);
      const cp = Math.cos(this.pitch / 2), sp = Math.sin(this.pitch / 2);
      const w = cy * cp, x = cy * sp, y = sy * cp, z = -sy * sp;
      const s = Math.hypot(x, y, z);
      const rotationAxis = s > 1e-9 ? { x: x / s, y: y / s, z: z / s } : { x: 0, y: 1, z: 0 };
      const name = session();
      await api.setHeadPose({ name, rotationAxis, rotationAngle: s > 1e-9 ? 2 * Math.atan2(s, w) : 0 },
        { headers: callHeaders(name) });
    });
  }

  by(dx: number, dy: number) {
    this.yaw = Math.max(-1.2, Math.min(1.2, this.yaw + dx * 0.008));
    this.pitch = Math.max(-0.5, Math.min(0.5, this.pitch + dy * 0.008));
    this.send();
  }

  reset() {
    this.yaw = this.pitch = 0;
    this.send();
  }
}

export function attachBrush(target: BrushTarget, head: HeadTurn) {
  const frame = el("live-frame");
  const cursor = el("cursor");
  const marker = el("hit-marker");
  const result = el("brush-result");
  let pointer = { x: 0.5, y: 0.5 };
  let mode: "" | "spray" | "dryer" | "turn" = "";
  let last = { x: 0, y: 0 };
  let timer = 0;
  let inFlight = false;

  // On-screen size of the brush: metres at the head (about the camera's
  // distance away) to pixels, for the default 0.6 rad field of view.
  const showCursor = () => {
    const shown = frame.getBoundingClientRect().height;
    const px = (2 * target.radius() * shown) / (2 * 1.2 * Math.tan(0.3));
    cursor.style.width = cursor.style.height = `${px}px`;
    cursor.style.left = `${pointer.x * 100}%`;
    cursor.style.top = `${pointer.y * 100}%`;
    cursor.className = target.tool();
  };
  const at = (e: PointerEvent) => {
    const r = frame.getBoundingClientRect();
    return { x: Math.min(1, Math.max(0, (e.clientX - r.left) / r.width)),
             y: Math.min(1, Math.max(0, (e.clientY - r.top) / r.height)) };
  };
  const imagePoint = () => ({ camera: target.camera(), width: frameWidth, height: frameHeight, ...pointer });

  const spray = async () => {
    if (inFlight) return;
    inFlight = true;
    const tool = target.tool();
    const name = target.session();
    try {
      const r = await api.applySubstance({
        name,
        substance: tool === "fixative" ? Substance.FIXATIVE : Substance.WATER,
        amount: 0.25 * target.strength(),
        strength: target.strength(),
        region: { shape: { case: "brush", value: { ...imagePoint(), radius: target.radius() } },
                  falloff: 0.5 * target.radius() },
      }, { headers: callHeaders(name) });
      const hit = r.brush?.hit ?? "none";
      frame.dataset.hit = hit;
      if (r.brush?.point) frame.dataset.hitPoint = JSON.stringify(r.brush.point);
      marker.hidden = !(hit === "hair" || hit === "scalp");
      marker.style.left = `${pointer.x * 100}%`;
      marker.style.top = `${pointer.y * 100}%`;
      result.textContent = hit === "hair" || hit === "scalp"
        ? `${tool === "fixative" ? "Fixative" : "Water"} on the ${hit}: ${r.nodesTouched} hair nodes, ${r.bonds} bonds`
        : hit === "body" ? "That is the neck or shoulders: no hair there" : "Missed: nothing under the brush";
    } catch (e) {
      target.error(describe(e));
    } finally {
      inFlight = false;
    }
  };

  // The dryer blows from where the pointer is while the button is held.
  const dryer = coalesced(async () => {
    const name = target.session();
    const on = mode === "dryer";
    try {
      await api.setEnvironment({ name, environment: { dryer: on
        ? { on: true, aim: imagePoint(), speed: 6 + 6 * target.strength(), temperature: 45 }
        : { on: false } } }, { headers: callHeaders(name) });
    } catch (e) {
      target.error(describe(e));
    }
  });

  frame.addEventListener("pointerdown", (e) => {
    if (e.button !== 0) return;
    e.preventDefault();
    frame.setPointerCapture(e.pointerId);
    pointer = at(e);
    last = { x: e.clientX, y: e.clientY };
    if (e.shiftKey) {
      mode = "turn";
      frame.classList.add("turning");
    } else if (target.tool() === "dryer") {
      mode = "dryer";
      dryer();
    } else {
      mode = "spray";
      void spray();
      timer = window.setInterval(() => void spray(), sprayPeriodMs);
    }
  });
  frame.addEventListener("pointermove", (e) => {
    pointer = at(e);
    cursor.hidden = false;
    showCursor();
    if (mode === "turn") {
      head.by(e.clientX - last.x, e.clientY - last.y);
      last = { x: e.clientX, y: e.clientY };
    } else if (mode === "dryer") {
      dryer();
    }
  });
  const end = () => {
    const wasDrying = mode === "dryer";
    window.clearInterval(timer);
    mode = "";
    if (wasDrying) dryer();
    frame.classList.remove("turning");
  };
  frame.addEventListener("pointerup", end);
  frame.addEventListener("pointercancel", end);
  frame.addEventListener("pointerleave", () => { cursor.hidden = true; });
  return { refresh: showCursor };
}
