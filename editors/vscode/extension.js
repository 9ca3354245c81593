// The gait extension: starts the gaitc language server (`gaitc lsp`, on stdio) for .gait files.
// Highlighting comes from syntaxes/gait.tmLanguage.json and needs no server; diagnostics,
// hover, completion, go to definition, the outline and formatting come from the server
// (docs/lsp.md in the gaitc repository).
"use strict";

const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

/** @type {LanguageClient | undefined} */
let client;

function serverOptions() {
  const config = vscode.workspace.getConfiguration("gait");
  const command = config.get("server.path", "gaitc") || "gaitc";
  const args = config.get("server.args", ["lsp"]);
  // No `transport`: the client then talks over the process's stdin/stdout as they are.
  // (TransportKind.stdio would append `--stdio`, which `gaitc lsp` does not take.)
  return { command, args };
}

async function start(context) {
  const options = serverOptions();
  client = new LanguageClient(
    "gait",
    "gait language server",
    { run: options, debug: options },
    {
      documentSelector: [{ language: "gait" }],
      synchronize: { fileEvents: vscode.workspace.createFileSystemWatcher("**/*.gait") },
    },
  );
  try {
    await client.start();
  } catch (err) {
    const shown = `${options.command} ${options.args.join(" ")}`;
    const choice = await vscode.window.showErrorMessage(
      `gait: could not start the language server (\`${shown}\`): ${err && err.message ? err.message : err}. ` +
        "Install gaitc (pip install gaitdsl with its [lsp] extra) or set gait.server.path.",
      "Open settings",
    );
    if (choice === "Open settings") {
      vscode.commands.executeCommand("workbench.action.openSettings", "gait.server");
    }
  }
}

async function restart(context) {
  if (client) {
    await client.stop().catch(() => undefined);
    client = undefined;
  }
  await start(context);
}

/** @param {vscode.ExtensionContext} context */
async function activate(context) {
  context.subscriptions.push(
    vscode.commands.registerCommand("gait.restartServer", () => restart(context)),
    vscode.workspace.onDidChangeConfiguration((e) => {
      if (e.affectsConfiguration("gait.server")) restart(context);
    }),
    { dispose: () => client && client.stop() },
  );
  await start(context);
}

async function deactivate() {
  if (client) await client.stop();
}

module.exports = { activate, deactivate };
