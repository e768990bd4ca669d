// Before / after: a copy of the session as it is now (its snapshot
// imported as a second session, which nothing steps), drawn beside the
// live view with the same camera; and saving a high-quality still.
import { Encoding } from "../../gen/hairsim/v1/hairsim_pb.js";
import { api, callHeaders } from "./api.js";
import { el } from "./dom.js";
import { frameHeight, frameWidth, type CameraInit } from "./live.js";

export class BeforeCopy {
  name = "";
  private url = "";

  async keep(live: string, camera: CameraInit) {
    await this.clear();
    const { snapshot } = await api.exportSnapshot({ name: live }, { headers: callHeaders(live) });
    const { session } = await api.importSnapshot({ snapshot }, { headers: callHeaders() });
    this.name = session?.name ?? "";
    el("before-note").textContent = `as it was at ${(session?.simulatedTime ?? 0).toFixed(1)} s`;
    await this.draw(camera);
    el("before").hidden = false;
  }

  async draw(camera: CameraInit) {
    if (!this.name) return;
    const r = await api.renderFrame({ name: this.name, options: {
      camera, width: frameWidth, height: frameHeight, encoding: Encoding.JPEG, quality: 90 } },
    { headers: callHeaders(this.name) });
    URL.revokeObjectURL(this.url);
    this.url = URL.createObjectURL(new Blob([r.image as BlobPart], { type: "image/jpeg" }));
    el<HTMLImageElement>("before-img").src = this.url;
  }

  async clear() {
    el("before").hidden = true;
    if (!this.name) return;
    const name = this.name;
    this.name = "";
    await api.deleteSession({ name }, { headers: callHeaders(name) }).catch(() => {});
  }
}

// A PNG at twice the live size with every strand drawn, downloaded.
export async function saveImage(name: string, camera: CameraInit) {
  const r = await api.renderFrame({ name, options: {
    camera, width: 2 * frameWidth, height: 2 * frameHeight, encoding: Encoding.PNG, maxStrandStride: 1 } },
  { headers: callHeaders(name) });
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([r.image as BlobPart], { type: "image/png" }));
  a.download = `hairsim-${r.simulatedTime.toFixed(1)}s.png`;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}
