# The walker's λ study as a Kubernetes Indexed Job: pod K (JOB_COMPLETION_INDEX, set by the
# Job controller) runs shard K of 25 and writes its part CSV to a shared volume. When the Job
# completes, merge with the same study flags, e.g. from a pod on the same volume:
#   walker lambda-study --merge 25 --out /study --md /study --task torque --iters 400
# The image needs the walker binary on its PATH (scripts/cluster/Dockerfile builds one), and
# the claim `walker-study` a volume every pod can write (ReadWriteMany).
apiVersion: batch/v1
kind: Job
metadata:
  name: walker-lambda-study
spec:
  completionMode: Indexed
  completions: 25
  parallelism: 25
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: gae-explained-walker:latest
          command: ["sh", "-c"]
          args:
            - >-
              walker lambda-study --threads 1 --shard "$JOB_COMPLETION_INDEX/25"
              --out /study --md /study $STUDY_FLAGS
          env:
            - name: STUDY_FLAGS
              value: "--task torque --iters 400 --eval-every 10"
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
          volumeMounts:
            - name: study
              mountPath: /study
      volumes:
        - name: study
          persistentVolumeClaim:
            claimName: walker-study
