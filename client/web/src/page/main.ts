// The salon page: one live session (its id in the address, so a reload or
// a server restart comes back to the same hair), drawn by a stream and
// changed by the brush, the weather and the head's pose.
import { Code } from "@connectrpc/connect";
import { HairInteraction, type Session } from "../../gen/hairsim/v1/hairsim_pb.js";
import { api, callHeaders, describe, isCode, setToken } from "./api.js";
import { attachBrush, HeadTurn, type Tool } from "./brush.js";
import { BeforeCopy, saveImage } from "./compare.js";
import { attachWeather, loadWeather, showSummary } from "./controls.js";
import { clearError, el, setConnection, showError } from "./dom.js";
import { LiveView, type CameraInit } from "./live.js";

let session = "";  // "sessions/ID"
let frameUrl = "";
const select = (id: string) => el<HTMLSelectElement>(id);
const camera = (): CameraInit => ({ kind: { case: "view", value: select("view").value }, distance: 1.2 });
const tool = () => (document.querySelector<HTMLInputElement>("input[name=tool]:checked")?.value ?? "water") as Tool;
const complain = (m: string) => showError(m, { reconnect: () => void boot() });

const live = new LiveView({
  frame(jpeg, m, rate) {
    URL.revokeObjectURL(frameUrl);
    frameUrl = URL.createObjectURL(jpeg);
    const img = el<HTMLImageElement>("frame");
    img.src = frameUrl;
    img.dataset.frame = String(m.frame);
    el("waiting").hidden = true;
    el("rate").textContent = `${rate.fps.toFixed(1)} fps · ${rate.ms.toFixed(0)} ms a frame · ${m.simulatedTime.toFixed(1)} s`;
    setConnection("live", "live");
    if (el("error").dataset.from === "live") clearError();
  },
  trouble(message, fatal, error) {
    setConnection(fatal ? "stopped" : "reconnecting…", "down");
    const gone = isCode(error, Code.NotFound);
    showError(fatal ? message : `${message}. Reconnecting…`,
      gone ? { startOver: () => void newSession() } : { reconnect: () => live.start(session, camera()) });
    el("error").dataset.from = "live";
  },
});
const head = new HeadTurn(() => session);
const before = new BeforeCopy();

function attached(s: Session) {
  session = s.name;
  history.replaceState(null, "", `?session=${encodeURIComponent(s.name.slice(s.name.indexOf("/") + 1))}`);
  loadWeather(s.environment);
  showSummary(s);
  el("waiting").hidden = false;
  live.start(session, camera());
}

async function newSession() {
  const color = select("color").value.split(",").map(Number);
  const { session: s } = await api.createSession({
    groom: { preset: select("groom").value, ...(color.length === 3 ? { color: { x: color[0], y: color[1], z: color[2] } } : {}) },
    seed: 1n,
    hairInteraction: select("interaction").value === "pairwise" ? HairInteraction.PAIRWISE : HairInteraction.VOLUMETRIC,
  }, { headers: callHeaders() }).catch((e) => { complain(describe(e)); throw e; });
  const old = session;
  attached(s!);
  await before.clear();
  if (old) await api.deleteSession({ name: old }, { headers: callHeaders(old) }).catch(() => {});
}

async function boot() {
  live.stop();
  setConnection("connecting…", "");
  const id = new URLSearchParams(location.search).get("session");
  try {
    if (!id) return await newSession();
    const name = `sessions/${id}`;
    const { session: s } = await api.getSession({ name }, { headers: callHeaders(name) });
    const preset = s!.groom?.preset ?? "";
    if ([...select("groom").options].some((o) => o.value === preset)) select("groom").value = preset;
    select("interaction").value = s!.hairInteraction === HairInteraction.PAIRWISE ? "pairwise" : "volumetric";
    attached(s!);
  } catch (e) {
    setConnection("stopped", "down");
    if (isCode(e, Code.NotFound)) showError(`${describe(e)}.`, { startOver: () => void newSession() });
    else showError(describe(e), { reconnect: () => void boot() });
  }
}

// The summary, once a second; a fault here shows in the live view too.
async function poll() {
  if (!session) return;
  try {
    const { session: s } = await api.getSession({ name: session }, { headers: callHeaders(session) });
    if (s) showSummary(s);
  } catch {
    setConnection("reconnecting…", "down");
  }
}

function wire() {
  const brush = attachBrush({
    session: () => session, camera, tool, error: complain,
    radius: () => Number(el<HTMLInputElement>("size").value) / 100,
    strength: () => Number(el<HTMLInputElement>("strength").value) / 100,
  }, head);
  attachWeather(() => session, complain);
  for (const r of document.querySelectorAll<HTMLInputElement>("input[name=tool]"))
    r.addEventListener("change", () => {
      el("hint-tool").textContent = { water: "spray water", fixative: "spray fixative", dryer: "blow-dry" }[tool()];
      brush.refresh();
    });
  el("size").addEventListener("input", brush.refresh);
  select("view").addEventListener("change", () => {
    live.start(session, camera());
    void before.draw(camera()).catch((e) => complain(describe(e)));
  });
  el("new-session").addEventListener("click", () => void newSession());
  el("reset-head").addEventListener("click", () => head.reset());
  el("keep").addEventListener("click", () => void before.keep(session, camera()).catch((e) => complain(describe(e))));
  el("save").addEventListener("click", () => void saveImage(session, camera()).catch((e) => complain(describe(e))));
  el<HTMLInputElement>("token").addEventListener("change", (e) => {
    setToken((e.target as HTMLInputElement).value);
    void boot();
  });
  setInterval(() => void poll(), 1000);
}

wire();
void boot();
