// The page's elements by id, and the error banner.
export function el<T extends HTMLElement = HTMLElement>(id: string): T {
  const e = document.getElementById(id);
  if (e === null) throw new Error(`page: no element #${id}`);
  return e as T;
}

export function setConnection(text: string, state: "live" | "down" | "") {
  const p = el("connection");
  p.textContent = text;
  p.className = `pill ${state}`;
}

export interface ErrorActions {
  reconnect?: () => void;
  startOver?: () => void;
}

// One message at a time, with the actions that can get out of it.
export function showError(message: string, actions: ErrorActions = {}) {
  el("error-text").textContent = message;
  const reconnect = el<HTMLButtonElement>("reconnect");
  const startOver = el<HTMLButtonElement>("error-new");
  reconnect.hidden = !actions.reconnect;
  reconnect.onclick = () => { clearError(); actions.reconnect?.(); };
  startOver.hidden = !actions.startOver;
  startOver.onclick = () => { clearError(); actions.startOver?.(); };
  el("error").hidden = false;
}

export function clearError() {
  el("error").hidden = true;
}

export const sleep = (ms: number, signal?: AbortSignal) =>
  new Promise<void>((resolve) => {
    const t = setTimeout(resolve, ms);
    signal?.addEventListener("abort", () => { clearTimeout(t); resolve(); }, { once: true });
  });

// A sender for a value that only matters at its newest: one call in
// flight, and one more after it if poked meanwhile (drags poke at 60 Hz).
export function coalesced(send: () => Promise<void>): () => void {
  let busy = false;
  let again = false;
  return function poke() {
    if (busy) {
      again = true;
      return;
    }
    busy = true;
    void (async () => {
      do {
        again = false;
        await send().catch(() => {});
      } while (again);
      busy = false;
    })();
  };
}
