// A WebSocket to the server that reconnects by itself (backoff 0.5 s .. 8 s) and reports
// its state to the connection indicator. The token travels as the subprotocol bearer.TOKEN.
import { token } from './api.js';

const indicator = () => document.getElementById('connection');

export function setConnection(state, text) {
  const node = indicator();
  if (!node) return;
  node.dataset.state = state;
  node.textContent = text ?? state;
}

// openSocket('/missions/ID/stream?particles=256', {onOpen, onMessage(msg), onClose(ev)})
// -> {send(obj), close()}. Messages are parsed JSON. onOpen runs on every (re)connection.
export function openSocket(path, handlers) {
  let ws = null;
  let closed = false;
  let delay = 500;
  let timer = null;
  const connect = () => {
    const url = new URL('/api/v1' + path, location.href);
    url.protocol = location.protocol === 'https:' ? 'wss:' : 'ws:';
    const t = token();
    setConnection('connecting', 'connecting…');
    ws = t ? new WebSocket(url, [`bearer.${t}`]) : new WebSocket(url);
    ws.onopen = () => {
      delay = 500;
      setConnection('open', 'live');
      handlers.onOpen?.();
    };
    ws.onmessage = (ev) => {
      let msg;
      try {
        msg = JSON.parse(ev.data);
      } catch {
        return;
      }
      handlers.onMessage?.(msg);
    };
    ws.onclose = (ev) => {
      handlers.onClose?.(ev);
      if (closed) return;
      // 1000 after a delete, 1008 policy (too slow): reconnect except after a normal close
      if (ev.code === 1000 && handlers.final?.()) {
        setConnection('idle', 'closed');
        return;
      }
      setConnection('down', `reconnecting in ${(delay / 1000).toFixed(1)} s`);
      timer = setTimeout(connect, delay);
      delay = Math.min(delay * 2, 8000);
    };
  };
  connect();
  return {
    send(obj) {
      if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(obj));
    },
    close() {
      closed = true;
      clearTimeout(timer);
      ws?.close(1000);
      setConnection('idle', 'idle');
    },
    get open() {
      return ws?.readyState === WebSocket.OPEN;
    },
  };
}
