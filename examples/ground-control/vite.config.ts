import { defineConfig } from "vite";

// A relative base, so the built page works from any path of any static server.
export default defineConfig({ base: "./", build: { outDir: "dist", sourcemap: true } });
