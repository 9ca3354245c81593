#!/usr/bin/env node
// Tokenizes .gait text with the extension's TextMate grammar, using the engine VS Code itself
// runs (vscode-textmate on the Oniguruma regex library compiled to WebAssembly), so what the
// tests see is what the editor shows.
//
//   node test/tokenize.js FILE...          one line per token: line:start-end  text  scopes
//   node test/tokenize.js --json < IN.json  IN: {"documents": [{"name", "text"}, ...]}
//     prints {"scopes": [stack, ...], "documents": [{"name", "tokens": [[line, start, end, i], ...]}]}
//     line is 1-based; start and end are 0-based columns counted in code points (as Python
//     counts them), end exclusive; i indexes "scopes", each a scope stack joined by spaces.

"use strict";

const fs = require("fs");
const path = require("path");
const oniguruma = require("vscode-oniguruma");
const vsctm = require("vscode-textmate");

const GRAMMAR = path.join(__dirname, "..", "syntaxes", "gait.tmLanguage.json");
const SCOPE = "source.gait";

async function loadGrammar() {
  const wasm = fs.readFileSync(require.resolve("vscode-oniguruma/release/onig.wasm"));
  await oniguruma.loadWASM(wasm.buffer.slice(wasm.byteOffset, wasm.byteOffset + wasm.byteLength));
  const registry = new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (patterns) => new oniguruma.OnigScanner(patterns),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async (scopeName) => {
      if (scopeName !== SCOPE) return null;
      return vsctm.parseRawGrammar(fs.readFileSync(GRAMMAR, "utf8"), GRAMMAR);
    },
  });
  const grammar = await registry.loadGrammar(SCOPE);
  if (!grammar) throw new Error(`no grammar for ${SCOPE} in ${GRAMMAR}`);
  return grammar;
}

// UTF-16 offsets (JavaScript's) to code point offsets (Python's) within one line.
function codePointIndex(line) {
  const at = new Array(line.length + 1);
  let cp = 0;
  for (let i = 0; i < line.length; i++) {
    at[i] = cp;
    const c = line.charCodeAt(i);
    if (c >= 0xd800 && c <= 0xdbff && i + 1 < line.length) {
      at[++i] = cp;
    }
    cp++;
  }
  at[line.length] = cp;
  return at;
}

// [[line, start, end, scopes], ...] for one text, the rule stack carried from line to line.
function tokenize(grammar, text) {
  const out = [];
  let stack = vsctm.INITIAL;
  text.split(/\r?\n/).forEach((line, n) => {
    const r = grammar.tokenizeLine(line, stack);
    const cp = codePointIndex(line);
    for (const t of r.tokens) {
      const end = Math.min(t.endIndex, line.length);
      if (end > t.startIndex) out.push([n + 1, cp[t.startIndex], cp[end], t.scopes.join(" "), line.slice(t.startIndex, end)]);
    }
    stack = r.ruleStack;
  });
  return out;
}

function readStdin() {
  return fs.readFileSync(0, "utf8");
}

async function main(argv) {
  const grammar = await loadGrammar();
  if (argv[0] === "--json") {
    const input = JSON.parse(readStdin());
    const scopes = [];
    const index = new Map();
    const documents = input.documents.map((d) => ({
      name: d.name,
      tokens: tokenize(grammar, d.text).map(([line, start, end, s]) => {
        if (!index.has(s)) {
          index.set(s, scopes.length);
          scopes.push(s);
        }
        return [line, start, end, index.get(s)];
      }),
    }));
    process.stdout.write(JSON.stringify({ scopes, documents }));
    return;
  }
  if (argv.length === 0) {
    process.stderr.write("usage: node test/tokenize.js FILE... | --json < IN.json\n");
    process.exitCode = 2;
    return;
  }
  for (const file of argv) {
    for (const [line, start, end, s, text] of tokenize(grammar, fs.readFileSync(file, "utf8"))) {
      process.stdout.write(`${file}:${line}:${start}-${end}\t${JSON.stringify(text)}\t${s}\n`);
    }
  }
}

main(process.argv.slice(2)).catch((e) => {
  process.stderr.write(`${e && e.stack ? e.stack : e}\n`);
  process.exitCode = 1;
});
