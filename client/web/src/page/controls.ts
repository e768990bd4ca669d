// The weather sliders (sent as one SetEnvironment, coalesced while a
// slider moves) and the session's summary (GetSession once a second).
import type { Environment, Session } from "../../gen/hairsim/v1/hairsim_pb.js";
import { api, callHeaders, describe } from "./api.js";
import { coalesced, el } from "./dom.js";

const slider = (id: string) => el<HTMLInputElement>(id);
const value = (id: string) => Number(slider(id).value);

// Each slider's readout, in the units a stylist uses.
const readouts: Record<string, (v: number) => string> = {
  size: (v) => `${v} cm`,
  strength: (v) => `${v}%`,
  wind: (v) => (v === 0 ? "calm" : `${v} m/s`),
  "wind-dir": (v) => {
    const names: Record<number, string> = { 0: "front", 90: "her left", [-90]: "her right", 180: "behind", [-180]: "behind" };
    return names[v] ?? `${v}°`;
  },
  gusts: (v) => (v === 0 ? "none" : `±${v}%`),
  humidity: (v) => `${v}%`,
  temperature: (v) => `${v} °C`,
};

export function showReadouts() {
  for (const [id, text] of Object.entries(readouts)) el(`${id}-out`).textContent = text(value(id));
}

// The sliders as the environment's wind, humidity and temperature. Wind
// "from" an azimuth: 0 is the face (+z), 90 the person's left (+x).
function environment() {
  const from = (value("wind-dir") * Math.PI) / 180;
  return {
    wind: {
      direction: { x: -Math.sin(from), y: 0, z: -Math.cos(from) },
      speed: value("wind"),
      gustAmplitude: value("gusts") / 100,
      gustFrequency: 0.5,
    },
    humidity: value("humidity") / 100,
    temperature: value("temperature"),
  };
}

// Sets the sliders from a session's environment (on attaching to one).
export function loadWeather(env: Environment | undefined) {
  const w = env?.wind;
  if (w?.speed !== undefined) slider("wind").value = String(w.speed);
  if (w?.gustAmplitude !== undefined) slider("gusts").value = String(Math.round(w.gustAmplitude * 100));
  if (w?.direction && w.direction.x ** 2 + w.direction.z ** 2 > 0)
    slider("wind-dir").value = String(Math.round((Math.atan2(-w.direction.x, -w.direction.z) * 180) / Math.PI / 15) * 15);
  if (env?.humidity !== undefined) slider("humidity").value = String(Math.round(env.humidity * 100));
  if (env?.temperature !== undefined) slider("temperature").value = String(env.temperature);
  showReadouts();
}

export function attachWeather(session: () => string, error: (m: string) => void) {
  const send = coalesced(async () => {
    const name = session();
    try {
      await api.setEnvironment({ name, environment: environment() }, { headers: callHeaders(name) });
    } catch (e) {
      error(describe(e));
    }
  });
  for (const id of Object.keys(readouts)) {
    slider(id).addEventListener("input", () => {
      showReadouts();
      if (id !== "size" && id !== "strength") send();
    });
  }
  showReadouts();
}

export function showSummary(s: Session) {
  const pct = (v: number) => `${(100 * v).toFixed(v < 0.1 ? 1 : 0)}%`;
  el<HTMLMeterElement>("wetness").value = s.meanWetness;
  el("wetness-text").textContent = pct(s.meanWetness);
  el<HTMLMeterElement>("fixative").value = s.meanFixative;
  el("fixative-text").textContent = pct(s.meanFixative);
  el("bonds").textContent = String(s.bonds);
  el("sim-time").textContent = `${s.simulatedTime.toFixed(1)} s`;
  el("session-name").textContent = s.name;
}
