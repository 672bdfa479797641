// SPDX-License-Identifier: GPL-3.0-or-later
//
// Flamenco job type "URP Cookbook Render": the frames of a .blend in chunks, after one bake task when the file
// holds URP Cookbook bakes (simulations, probe volumes) that are missing or stale, or when a bake is asked for.
//
// Install: copy this file into the "scripts" folder beside the flamenco-manager executable (or run
// `scripts/farm.py install-job-type DIR`); the Manager reads it on every job compile and lists it as the job
// type "urp-cookbook". Submit with scripts/farm.py, which sends every setting (the Manager fills in no defaults).
//
// What runs where: the bake task has the task type "urp-bake", so only Workers listing "urp-bake" in their
// task_types (flamenco-worker.yaml) take it: their Blender must have the URP Cookbook extension enabled. It runs
// scripts/bake.py (copied next to the job's .blend by farm.py), which bakes into the job's copy and saves it.
// The render tasks ("blender") depend on it and need only a plain Blender: the bakes are in the file, or in the
// urp_bake folder next to it on the shared storage.

const JOB_TYPE = {
    label: "URP Cookbook Render",
    description: "Render frames of a .blend in chunks, baking its URP Cookbook simulations and probe volumes first",
    settings: [
        { key: "blendfile", type: "string", subtype: "file_path", required: true,
          description: "The job's own copy of the .blend, on the shared storage" },
        { key: "frames", type: "string", required: true, eval: "f'{C.scene.frame_start}-{C.scene.frame_end}'",
          description: "Frames to render: '1-30', '3, 5-10, 47'" },
        { key: "chunk_size", type: "int32", default: 1, required: true,
          description: "Frames per render task" },
        { key: "render_output_path", type: "string", subtype: "hashed_file_path", required: true,
          description: "Output path; ###### becomes the frame number, Blender adds the format's extension" },
        { key: "format", type: "string", required: true,
          choices: ["PNG", "JPEG", "OPEN_EXR", "OPEN_EXR_MULTILAYER", "TIFF"],
          eval: "C.scene.render.image_settings.file_format",
          description: "Image format of the frames (Blender's --render-format)" },
        { key: "bake", type: "bool", default: false, required: true,
          description: "Bake first, on a Worker with the URP Cookbook extension (task type urp-bake)" },
        { key: "bake_script", type: "string", subtype: "file_path", required: true,
          description: "scripts/bake.py of the URP Cookbook, on the shared storage (farm.py puts it by the .blend)" },
    ]
};

const FORMATS = new Set(JOB_TYPE.settings.find((s) => s.key == "format").choices);

function compileJob(job) {
    const settings = job.settings;
    checkSettings(settings);

    let bakeTask = null;
    if (settings.bake) {
        bakeTask = author.Task("bake", "urp-bake");
        bakeTask.addCommand(author.Command("blender-render", {
            exe: "{blender}",
            exeArgs: "{blenderArgs}",
            argsBefore: [],
            blendfile: settings.blendfile,
            args: ["--python-exit-code", "1", "--python", settings.bake_script, "--"],
        }));
        job.addTask(bakeTask);
    }

    for (const chunk of frameChunker(settings.frames, settings.chunk_size)) {
        const task = author.Task(`render-${chunk}`, "blender");
        task.addCommand(author.Command("blender-render", {
            exe: "{blender}",
            exeArgs: "{blenderArgs}",
            argsBefore: [],
            blendfile: settings.blendfile,
            args: [
                "--render-output", settings.render_output_path,
                "--render-format", settings.format,
                "--render-frame", chunk.replaceAll("-", ".."), // Blender writes a range as A..B
            ],
        }, frameCount(chunk)));
        if (bakeTask) {
            task.addDependency(bakeTask);
        }
        job.addTask(task);
    }
}

// The Manager enforces neither "required" nor "choices": refuse a job that would fail on every Worker.
function checkSettings(settings) {
    for (const setting of JOB_TYPE.settings) {
        if (settings[setting.key] === undefined || settings[setting.key] === null) {
            throw `setting ${setting.key} is missing`;
        }
    }
    if (!FORMATS.has(settings.format)) {
        throw `format ${settings.format} is not one of ${Array.from(FORMATS).join(", ")}`;
    }
    if (!(settings.chunk_size >= 1)) {
        throw `chunk_size must be 1 or more, not ${settings.chunk_size}`;
    }
    if (settings.render_output_path.indexOf("#") < 0) {
        throw `render_output_path needs #s for the frame number, not ${settings.render_output_path}`;
    }
}

// How many frames a chunk ("1-4" or "7") renders: the render command's steps.
function frameCount(chunk) {
    let count = 0;
    for (const part of `${chunk}`.split(",")) {
        const ends = part.split("-").map((v) => parseInt(v, 10));
        count += ends.length == 2 ? ends[1] - ends[0] + 1 : 1;
    }
    return count;
}
