#!/usr/bin/env node
// Loads extension.js outside VS Code, with `vscode` and the language client replaced by
// recorders, activates it, and prints as JSON how it started the server:
//   node test/extension.js ['{"gait.server.path": "/x/gaitc"}']   (settings, optional)
"use strict";

const Module = require("module");
const path = require("path");

const settings = JSON.parse(process.argv[2] || "{}");
const record = { clients: [], commands: [], errors: [] };

const vscode = {
  workspace: {
    getConfiguration: (section) => ({
      get: (key, fallback) => {
        const full = `${section}.${key}`;
        return Object.prototype.hasOwnProperty.call(settings, full) ? settings[full] : fallback;
      },
    }),
    createFileSystemWatcher: (glob) => ({ glob, dispose() {} }),
    onDidChangeConfiguration: () => ({ dispose() {} }),
  },
  window: { showErrorMessage: async (message) => record.errors.push(message) },
  commands: {
    registerCommand: (name) => {
      record.commands.push(name);
      return { dispose() {} };
    },
    executeCommand: async () => undefined,
  },
};

class LanguageClient {
  constructor(id, name, serverOptions, clientOptions) {
    record.clients.push({ id, name, serverOptions, documentSelector: clientOptions.documentSelector });
  }
  async start() {
    if (settings["test.startFails"]) throw new Error("spawn gaitc ENOENT");
  }
  async stop() {}
}

const load = Module._load;
Module._load = function (request, parent, isMain) {
  if (request === "vscode") return vscode;
  if (request === "vscode-languageclient/node") return { LanguageClient };
  return load.call(this, request, parent, isMain);
};

const extension = require(path.join(__dirname, "..", "extension.js"));
const context = { subscriptions: [] };
extension
  .activate(context)
  .then(() => {
    record.subscriptions = context.subscriptions.length;
    process.stdout.write(JSON.stringify(record));
  })
  .catch((e) => {
    process.stderr.write(`${e && e.stack ? e.stack : e}\n`);
    process.exitCode = 1;
  });
